<?xml version="1.0"?>
<robot name="r" xmlns:tribo="urn:tribo:urdf:1">
  <link name="base"/>
  <link name="arm">
    <inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>
    <collision><origin xyz="0 0 0"/><geometry><cylinder radius="0.01" length="0.02"/></geometry></collision>
    <collision><origin xyz="0 0 0"/><geometry><cylinder radius="0.02" length="0.02"/></geometry></collision>
  </link>
  <joint name="hinge" type="revolute">
    <parent link="base"/>
    <child link="arm"/>
    <origin xyz="0.1 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
    <tribo:friction mu="0.3"/>
  </joint>
</robot>
