<?xml version="1.0" encoding="UTF-8"?>
<!-- The aisle of a parking lot, 120 m long, along x; its one 6 m lane is centred on y = 0
     (a one-way edge lays its lane to the right of the node line). -->
<nodes>
  <node id="A" x="-60" y="3" type="priority"/>
  <node id="B" x="60" y="3" type="priority"/>
</nodes>
