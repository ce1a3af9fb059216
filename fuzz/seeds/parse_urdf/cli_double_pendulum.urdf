<?xml version="1.0"?>
<!-- A planar double pendulum: two degrees of freedom, so driving one joint is not enough. -->
<robot name="double_pendulum" xmlns:tribo="urn:tribo:urdf:1">
  <link name="base"/>
  <link name="upper">
    <inertial>
      <origin xyz="0.25 0 0"/>
      <mass value="1"/>
      <inertia ixx="1e-4" ixy="0" ixz="0" iyy="0.0208" iyz="0" izz="0.0208"/>
    </inertial>
  </link>
  <link name="lower">
    <inertial>
      <origin xyz="0.25 0 0"/>
      <mass value="1"/>
      <inertia ixx="1e-4" ixy="0" ixz="0" iyy="0.0208" iyz="0" izz="0.0208"/>
    </inertial>
  </link>
  <joint name="shoulder" type="continuous">
    <parent link="base"/>
    <child link="upper"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="elbow" type="continuous">
    <parent link="upper"/>
    <child link="lower"/>
    <origin xyz="0.5 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
</robot>
