<?xml version="1.0" encoding="UTF-8"?>
<!-- The crossroads' vehicle types and routes with three times the traffic, so that queues
     build at the red lights (the paper's Fig. 8). The ego drives in from the west and
     waits at the stop line. -->
<routes xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/routes_file.xsd">
  <vTypeDistribution id="mixed">
    <vType id="car_small" vClass="passenger" length="3.7" width="1.65" height="1.45" minGap="2.0" probability="0.25"/>
    <vType id="car" vClass="passenger" length="4.5" width="1.8" height="1.48" minGap="2.5" probability="0.35"/>
    <vType id="car_large" vClass="passenger" length="4.95" width="1.9" height="1.6" minGap="2.5" probability="0.15"/>
    <vType id="van" vClass="delivery" length="5.4" width="2.0" height="2.3" minGap="2.5" probability="0.36"/>
    <vType id="bus" vClass="bus" length="12.0" width="2.55" height="3.1" minGap="3.0" accel="1.2" probability="0.06"/>
    <vType id="truck" vClass="truck" length="10.0" width="2.5" height="3.6" minGap="3.0" accel="1.0" probability="0.07"/>
  </vTypeDistribution>
  <vType id="ego_type" vClass="passenger" length="4.9" width="1.85" height="1.5" minGap="2.5" color="1,0,0"/>

  <route id="WN" edges="W2C C2N"/>
  <route id="WE" edges="W2C C2E"/>
  <route id="EW" edges="E2C C2W"/>
  <route id="NS" edges="N2C C2S"/>
  <route id="SN" edges="S2C C2N"/>
  <route id="ES" edges="E2C C2S"/>
  <route id="NE" edges="N2C C2E"/>
  <route id="SW" edges="S2C C2W"/>

  <flow id="we" type="mixed" route="WE" begin="0" end="300" probability="0.36" departLane="random" departSpeed="max"/>
  <flow id="ew" type="mixed" route="EW" begin="0" end="300" probability="0.36" departLane="random" departSpeed="max"/>
  <flow id="ns" type="mixed" route="NS" begin="0" end="300" probability="0.36" departLane="random" departSpeed="max"/>
  <flow id="sn" type="mixed" route="SN" begin="0" end="300" probability="0.36" departLane="random" departSpeed="max"/>
  <flow id="es" type="mixed" route="ES" begin="0" end="300" probability="0.12" departSpeed="max"/>
  <flow id="ne" type="mixed" route="NE" begin="0" end="300" probability="0.12" departSpeed="max"/>
  <flow id="sw" type="mixed" route="SW" begin="0" end="300" probability="0.12" departSpeed="max"/>
  <!-- The ego drives in at 40 s and waits at the western stop line for the rest of the run. -->
  <vehicle id="ego" type="ego_type" route="WE" depart="40" departLane="0" departSpeed="max">
    <stop lane="W2C_0" endPos="-2" duration="100000"/>
  </vehicle>
</routes>
