<?xml version="1.0"?>
<!-- A chain whose joint axes are not aligned with their frames' axes (and frames turned by rpy),
     with a fixed tool link and a prismatic joint along a skew axis: a Pinocchio reference
     fixture. The axes are unit vectors written exactly. -->
<robot name="skew_chain">
  <link name="root"/>
  <link name="l1">
    <inertial><origin xyz="0.05 0.02 0.1" rpy="0.1 0.2 0.3"/><mass value="2.5"/>
      <inertia ixx="0.02" ixy="0.001" ixz="-0.002" iyy="0.018" iyz="0.0005" izz="0.01"/></inertial>
  </link>
  <link name="l2">
    <inertial><origin xyz="0.15 -0.01 0.02"/><mass value="1.8"/>
      <inertia ixx="0.003" ixy="0.0002" ixz="0" iyy="0.016" iyz="0" izz="0.015"/></inertial>
  </link>
  <link name="l3">
    <inertial><origin xyz="0.0 0.1 0.03" rpy="-0.4 0 0.1"/><mass value="1.1"/>
      <inertia ixx="0.006" ixy="0" ixz="0" iyy="0.0015" iyz="0" izz="0.0058"/></inertial>
  </link>
  <link name="l4">
    <inertial><origin xyz="0.03 0.0 0.05"/><mass value="0.6"/>
      <inertia ixx="0.0007" ixy="0" ixz="0.0001" iyy="0.0008" iyz="0" izz="0.0004"/></inertial>
  </link>
  <link name="tip">
    <inertial><origin xyz="0.02 0.01 0.03"/><mass value="0.4"/>
      <inertia ixx="0.0002" ixy="0" ixz="0" iyy="0.0003" iyz="0" izz="0.0002"/></inertial>
  </link>
  <joint name="a1" type="revolute">
    <parent link="root"/><child link="l1"/>
    <origin xyz="0.1 -0.05 0.2" rpy="0.2 -0.1 0.4"/>
    <axis xyz="0.48 0.6 0.64"/>
    <limit lower="-3.1" upper="3.1" effort="100" velocity="2"/>
  </joint>
  <joint name="a2" type="revolute">
    <parent link="l1"/><child link="l2"/>
    <origin xyz="0.05 0.1 0.25" rpy="-0.3 0.5 0"/>
    <axis xyz="0.6 0 -0.8"/>
    <limit lower="-3.1" upper="3.1" effort="100" velocity="2"/>
  </joint>
  <joint name="a3" type="prismatic">
    <parent link="l2"/><child link="l3"/>
    <origin xyz="0.3 0 0.02" rpy="0 0 0.6"/>
    <axis xyz="0 0.8 0.6"/>
    <limit lower="-0.2" upper="0.2" effort="100" velocity="1"/>
  </joint>
  <joint name="a4" type="continuous">
    <parent link="l3"/><child link="l4"/>
    <origin xyz="0 0.2 0.05" rpy="0.7 0.1 -0.2"/>
    <axis xyz="0.36 0.48 0.8"/>
  </joint>
  <joint name="tool_mount" type="fixed">
    <parent link="l4"/><child link="tip"/>
    <origin xyz="0.04 0.0 0.1" rpy="0.3 0 0.2"/>
  </joint>
</robot>
