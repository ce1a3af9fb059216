<?xml version="1.0"?>
<!-- Bad input: a tribo:friction inside a link instead of a joint. -->
<robot name="misplaced_tag" xmlns:tribo="urn:tribo:urdf:1">
  <link name="base"/>
  <link name="arm">
    <tribo:friction mu="0.3" pin_radius="0.01"/>
  </link>
  <joint name="hinge" type="continuous">
    <parent link="base"/>
    <child link="arm"/>
    <axis xyz="0 0 1"/>
  </joint>
</robot>
