<?xml version="1.0"?>
<!--
  A slider-crank whose crank (0.20 m) is longer than its rod (0.15 m), without friction. At crank
  angle 0 the loop closes (0.20 + 0.15 = 0.35); the rod reaches the cylinder axis only while
  0.20 sin(angle) <= 0.15, i.e. up to asin(0.75) = 48.59 deg: driven in 5 deg steps the crank
  locks between sample 9 (45 deg) and sample 10 (50 deg).
-->
<robot name="long_crank" xmlns:tribo="urn:tribo:urdf:1">
  <link name="ground"/>
  <link name="crank">
    <inertial>
      <origin xyz="0.1 0 0"/>
      <mass value="1"/>
      <inertia ixx="1e-4" ixy="0" ixz="0" iyy="3.4e-3" iyz="0" izz="3.4e-3"/>
    </inertial>
  </link>
  <link name="rod">
    <inertial>
      <origin xyz="0.075 0 0"/>
      <mass value="1"/>
      <inertia ixx="1e-4" ixy="0" ixz="0" iyy="1.9e-3" iyz="0" izz="1.9e-3"/>
    </inertial>
  </link>
  <link name="piston">
    <inertial>
      <mass value="1"/>
      <inertia ixx="1e-3" ixy="0" ixz="0" iyy="1e-3" iyz="0" izz="1e-3"/>
    </inertial>
  </link>
  <joint name="crank_joint" type="continuous">
    <parent link="ground"/>
    <child link="crank"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="crank_pin" type="continuous">
    <parent link="crank"/>
    <child link="rod"/>
    <origin xyz="0.2 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="slider" type="prismatic">
    <parent link="ground"/>
    <child link="piston"/>
    <origin xyz="0.35 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1" upper="1" effort="1000" velocity="10"/>
  </joint>
  <tribo:loop_joint name="piston_pin" type="revolute">
    <parent link="rod"/>
    <child link="piston"/>
    <origin xyz="0.15 0 0"/>
    <axis xyz="0 0 1"/>
  </tribo:loop_joint>
</robot>
