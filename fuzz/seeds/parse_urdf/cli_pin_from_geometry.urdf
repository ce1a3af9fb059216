<?xml version="1.0"?>
<!-- A pendulum whose pin radius comes from a collision cylinder coaxial with the joint (axis z
     through the joint origin), and a slider whose reaction arm comes from the child's box. -->
<robot name="pin_from_geometry" xmlns:tribo="urn:tribo:urdf:1">
  <link name="base"/>
  <link name="arm">
    <inertial>
      <origin xyz="0.2 0 0"/>
      <mass value="1"/>
      <inertia ixx="1e-4" ixy="0" ixz="0" iyy="0.0134" iyz="0" izz="0.0134"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.012" length="0.03"/></geometry>
    </collision>
  </link>
  <link name="block">
    <inertial>
      <mass value="0.5"/>
      <inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/>
    </inertial>
    <collision>
      <geometry><box size="0.08 0.02 0.02"/></geometry>
    </collision>
  </link>
  <joint name="hinge" type="continuous">
    <parent link="base"/>
    <child link="arm"/>
    <axis xyz="0 0 1"/>
    <tribo:friction mu="0.2"/>
  </joint>
  <joint name="guide" type="prismatic">
    <parent link="arm"/>
    <child link="block"/>
    <origin xyz="0.3 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.1" upper="0.1" effort="100" velocity="1"/>
    <tribo:friction mu="0.1" preload="0.5"/>
  </joint>
</robot>
