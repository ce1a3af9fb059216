<?xml version="1.0"?>
<!-- A spatial chain: the second axis (x) is not parallel to the first (z). -->
<robot name="spatial" xmlns:tribo="urn:tribo:urdf:1">
  <link name="base"/>
  <link name="yaw">
    <inertial>
      <origin xyz="0.1 0 0"/>
      <mass value="1"/>
      <inertia ixx="1e-3" ixy="0" ixz="0" iyy="1e-3" iyz="0" izz="1e-3"/>
    </inertial>
  </link>
  <link name="roll">
    <inertial>
      <origin xyz="0.1 0 0"/>
      <mass value="1"/>
      <inertia ixx="1e-3" ixy="0" ixz="0" iyy="1e-3" iyz="0" izz="1e-3"/>
    </inertial>
  </link>
  <joint name="j_yaw" type="continuous">
    <parent link="base"/>
    <child link="yaw"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="j_roll" type="continuous">
    <parent link="yaw"/>
    <child link="roll"/>
    <origin xyz="0.2 0 0"/>
    <axis xyz="1 0 0"/>
  </joint>
</robot>
