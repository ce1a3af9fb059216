<?xml version="1.0"?>
<!-- Bad input: link "b" is the child of two tree joints (a loop written as a tree joint). -->
<robot name="two_parents" xmlns:tribo="urn:tribo:urdf:1">
  <link name="base"/>
  <link name="a"/>
  <link name="b"/>
  <joint name="j1" type="continuous">
    <parent link="base"/>
    <child link="a"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="j2" type="continuous">
    <parent link="base"/>
    <child link="b"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="j3" type="continuous">
    <parent link="a"/>
    <child link="b"/>
    <origin xyz="0.1 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
</robot>
