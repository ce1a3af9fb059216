<?xml version="1.0"?>
<!-- A slider-crank whose pin radii and slider reaction arm come from collision geometry
     (tests/urdf_import.rs). Planar in xy, revolute axes z. -->
<robot name="slider_crank" xmlns:tribo="urn:tribo:urdf:1">
  <link name="ground"/>

  <link name="crank">
    <inertial>
      <origin xyz="0.0381 0 0" rpy="0 0 0"/>
      <mass value="2.26"/>
      <inertia ixx="7.0625e-4" ixy="0" ixz="0" iyy="0.00544" iyz="0" izz="0.00544"/>
    </inertial>
    <!-- The main journal: coaxial with crank_joint, gives its pin radius. -->
    <collision>
      <geometry><cylinder radius="0.02" length="0.03"/></geometry>
    </collision>
  </link>

  <!-- The inertial frame is turned a quarter turn about z: the link-axes inertia swaps ixx and iyy. -->
  <link name="rod">
    <inertial>
      <origin xyz="0.143 0 0" rpy="0 0 1.5707963267948966"/>
      <mass value="3.36"/>
      <inertia ixx="0.048" ixy="0" ixz="0" iyy="1.05e-3" iyz="0" izz="0.048"/>
    </inertial>
    <collision>
      <origin xyz="0.143 0 0" rpy="0 0 0"/>
      <geometry><box size="0.286 0.025 0.015"/></geometry>
    </collision>
    <!-- Big end, at the crank pin. -->
    <collision>
      <geometry><cylinder radius="0.0125" length="0.02"/></geometry>
    </collision>
    <!-- Small end, at the piston pin. -->
    <collision>
      <origin xyz="0.286 0 0"/>
      <geometry><cylinder radius="0.01" length="0.02"/></geometry>
    </collision>
  </link>

  <link name="piston">
    <inertial>
      <mass value="2.72"/>
      <inertia ixx="1.2987e-3" ixy="0" ixz="0" iyy="0.005" iyz="0" izz="0.005"/>
    </inertial>
    <collision>
      <geometry><box size="0.1 0.06 0.06"/></geometry>
    </collision>
  </link>

  <joint name="crank_joint" type="continuous">
    <parent link="ground"/>
    <child link="crank"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <tribo:friction mu="0.3"/>
  </joint>

  <joint name="crank_pin" type="continuous">
    <parent link="crank"/>
    <child link="rod"/>
    <origin xyz="0.0762 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 2"/>
    <tribo:friction mu="0.3" model="linear" preload="0.5" stiction_velocity="0.01"/>
  </joint>

  <joint name="slider" type="prismatic">
    <parent link="ground"/>
    <child link="piston"/>
    <origin xyz="0.3622 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.16" upper="0.005" effort="100000" velocity="30"/>
    <dynamics friction="1.5" damping="0.2"/>
    <tribo:friction mu="0.1"/>
  </joint>

  <!-- Closes the loop; the piston has no coaxial cylinder, so the rod's small end gives R. -->
  <tribo:loop_joint name="piston_pin" type="revolute">
    <parent link="rod"/>
    <child link="piston"/>
    <origin xyz="0.286 0 0" rpy="0 0 0"/>
    <tribo:child_origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <tribo:friction mu="0.25" thrust_radius="0.015" bending_arm="0.04"/>
  </tribo:loop_joint>
</robot>
