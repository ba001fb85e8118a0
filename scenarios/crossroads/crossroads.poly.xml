<?xml version="1.0" encoding="UTF-8"?>
<!-- Buildings on the four corners, as SUMO polygons of type "building"; the height [m] is a
     generic parameter (velopose extrudes the footprint from the ground to it). -->
<additional xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/additional_file.xsd">
  <poly id="ne_1" type="building" color="0.6,0.6,0.6" fill="1" layer="1" shape="14,14 40,14 40,36 14,36"><param key="height" value="12"/></poly>
  <poly id="ne_2" type="building" color="0.6,0.6,0.6" fill="1" layer="1" shape="48,14 80,14 80,30 48,30"><param key="height" value="8"/></poly>
  <poly id="nw_1" type="building" color="0.6,0.6,0.6" fill="1" layer="1" shape="-14,14 -14,44 -34,44 -34,24 -44,24 -44,14"><param key="height" value="18"/></poly>
  <poly id="nw_2" type="building" color="0.6,0.6,0.6" fill="1" layer="1" shape="-14,52 -14,80 -30,80 -30,52"><param key="height" value="10"/></poly>
  <poly id="sw_1" type="building" color="0.6,0.6,0.6" fill="1" layer="1" shape="-14,-14 -44,-14 -44,-40 -14,-40"><param key="height" value="15"/></poly>
  <poly id="sw_2" type="building" color="0.6,0.6,0.6" fill="1" layer="1" shape="-52,-14 -90,-14 -90,-32 -52,-32"><param key="height" value="9"/></poly>
  <poly id="se_1" type="building" color="0.6,0.6,0.6" fill="1" layer="1" shape="14,-14 14,-30 30,-30 30,-46 44,-46 44,-14"><param key="height" value="14"/></poly>
  <poly id="se_2" type="building" color="0.6,0.6,0.6" fill="1" layer="1" shape="14,-54 36,-54 36,-84 14,-84"><param key="height" value="11"/></poly>
</additional>
