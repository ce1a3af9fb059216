<?xml version="1.0"?>
<robot name="slide" xmlns:tribo="urn:tribo:urdf:1">
  <link name="base"/>
  <link name="block">
    <inertial><mass value="1"/><inertia ixx="1e-3" ixy="0" ixz="0" iyy="1e-3" iyz="0" izz="1e-3"/></inertial>
    <collision>
      <geometry><mesh filename="package://no_such_package/block.stl"/></geometry>
    </collision>
  </link>
  <joint name="guide" type="prismatic">
    <parent link="base"/>
    <child link="block"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
    <tribo:friction mu="0.2"/>
  </joint>
</robot>
