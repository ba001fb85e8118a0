<?xml version="1.0" encoding="UTF-8"?>
<!-- A signalized four-way crossing at the origin, arms 200 m long (netconvert keeps these
     coordinates: it is run with offset.disable-normalization). -->
<nodes xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/nodes_file.xsd">
  <node id="C" x="0" y="0" type="traffic_light"/>
  <node id="N" x="0" y="200" type="priority"/>
  <node id="S" x="0" y="-200" type="priority"/>
  <node id="E" x="200" y="0" type="priority"/>
  <node id="W" x="-200" y="0" type="priority"/>
</nodes>
