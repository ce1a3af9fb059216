<?xml version="1.0"?>
<robot name="r" xmlns:tribo="urn:tribo:urdf:2">
  <link name="base"/>
  <tribo:loop_joint name="l" type="fixed"/>
</robot>
