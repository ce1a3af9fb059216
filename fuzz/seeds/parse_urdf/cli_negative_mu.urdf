<?xml version="1.0"?>
<!-- Bad input: a negative friction coefficient. -->
<robot name="negative_mu" xmlns:tribo="urn:tribo:urdf:1">
  <link name="base"/>
  <link name="arm"/>
  <joint name="hinge" type="continuous">
    <parent link="base"/>
    <child link="arm"/>
    <axis xyz="0 0 1"/>
    <tribo:friction pin_radius="0.01" mu="-1"/>
  </joint>
</robot>
