<?xml version="1.0" encoding="UTF-8"?>
<edges>
  <edge id="aisle" from="A" to="B" numLanes="1" speed="4.0" width="6.0"/>
</edges>
