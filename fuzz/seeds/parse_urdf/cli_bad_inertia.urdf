<?xml version="1.0"?>
<!-- Bad input: principal moments 1, 1, 3 violate the triangle inequality. -->
<robot name="bad_inertia" xmlns:tribo="urn:tribo:urdf:1">
  <link name="base"/>
  <link name="arm">
    <inertial>
      <mass value="1"/>
      <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="3"/>
    </inertial>
  </link>
  <joint name="hinge" type="continuous">
    <parent link="base"/>
    <child link="arm"/>
    <axis xyz="0 0 1"/>
  </joint>
</robot>
