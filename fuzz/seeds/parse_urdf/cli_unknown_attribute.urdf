<?xml version="1.0"?>
<!-- Bad input: an attribute tribo:friction does not define (radius, for pin_radius). -->
<robot name="unknown_attribute" xmlns:tribo="urn:tribo:urdf:1">
  <link name="base"/>
  <link name="arm"/>
  <joint name="hinge" type="continuous">
    <parent link="base"/>
    <child link="arm"/>
    <axis xyz="0 0 1"/>
    <tribo:friction mu="0.3" radius="0.01"/>
  </joint>
</robot>
