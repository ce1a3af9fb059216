<?xml version="1.0"?>
<!-- Bad input: a non-finite number in an origin. -->
<robot name="non_finite" xmlns:tribo="urn:tribo:urdf:1">
  <link name="base"/>
  <link name="arm"/>
  <joint name="hinge" type="continuous">
    <parent link="base"/>
    <child link="arm"/>
    <origin xyz="0 inf 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
</robot>
