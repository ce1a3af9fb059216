<?xml version="1.0"?>
<!-- A cylindrical-coordinate robot with two prismatic joints (vertical lift, horizontal reach)
     between revolute ones, and a continuous tool roll: a Pinocchio reference fixture. -->
<robot name="prismatic_arm">
  <link name="base"/>
  <link name="column">
    <inertial><origin xyz="0.01 0 0.3"/><mass value="8.0"/>
      <inertia ixx="0.25" ixy="0" ixz="0.002" iyy="0.25" iyz="0" izz="0.04"/></inertial>
  </link>
  <link name="carriage">
    <inertial><origin xyz="0.05 0.01 0"/><mass value="3.0"/>
      <inertia ixx="0.01" ixy="0.001" ixz="0" iyy="0.015" iyz="0" izz="0.012"/></inertial>
  </link>
  <link name="boom">
    <inertial><origin xyz="0.2 0 0.01" rpy="0 0.05 0"/><mass value="2.0"/>
      <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.03"/></inertial>
  </link>
  <link name="tool">
    <inertial><origin xyz="0 0.02 0.04"/><mass value="0.7"/>
      <inertia ixx="0.0008" ixy="0" ixz="0" iyy="0.0009" iyz="0.0001" izz="0.0005"/></inertial>
  </link>
  <joint name="turn" type="revolute">
    <parent link="base"/><child link="column"/>
    <origin xyz="0 0 0.1"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.1" upper="3.1" effort="100" velocity="2"/>
  </joint>
  <joint name="lift" type="prismatic">
    <parent link="column"/><child link="carriage"/>
    <origin xyz="0.08 0 0.4"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.3" upper="0.3" effort="500" velocity="1"/>
  </joint>
  <joint name="reach" type="prismatic">
    <parent link="carriage"/><child link="boom"/>
    <origin xyz="0.1 0 0" rpy="0 0 0.2"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.2" upper="0.4" effort="300" velocity="1"/>
  </joint>
  <joint name="roll" type="continuous">
    <parent link="boom"/><child link="tool"/>
    <origin xyz="0.45 0 0" rpy="0 1.5707963267948966 0"/>
    <axis xyz="0 0 1"/>
  </joint>
</robot>
