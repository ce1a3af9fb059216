<?xml version="1.0"?>
<!-- Bad input: a revolute friction tag without pin_radius and no collision cylinder to take it from. -->
<robot name="no_pin_radius" xmlns:tribo="urn:tribo:urdf:1">
  <link name="base"/>
  <link name="arm"/>
  <joint name="hinge" type="continuous">
    <parent link="base"/>
    <child link="arm"/>
    <axis xyz="0 0 1"/>
    <tribo:friction mu="0.3"/>
  </joint>
</robot>
