<?xml version="1.0" encoding="UTF-8"?>
<!-- Only the ego moves: down the aisle at walking-to-cycling pace. The parked cars are static
     vehicles of scenario.yaml. -->
<routes>
  <vType id="ego_type" vClass="passenger" length="4.9" width="1.85" height="1.5" maxSpeed="4.0"/>
  <vehicle id="ego" type="ego_type" depart="0" departSpeed="max">
    <route edges="aisle"/>
  </vehicle>
</routes>
