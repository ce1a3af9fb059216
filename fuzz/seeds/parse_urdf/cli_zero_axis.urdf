<?xml version="1.0"?>
<!-- Bad input: a revolute joint with a zero axis. -->
<robot name="zero_axis" xmlns:tribo="urn:tribo:urdf:1">
  <link name="base"/>
  <link name="arm"/>
  <joint name="hinge" type="continuous">
    <parent link="base"/>
    <child link="arm"/>
    <axis xyz="0 0 0"/>
  </joint>
</robot>
