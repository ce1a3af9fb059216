<?xml version="1.0"?>
<!--
  A planar Grashof crank-rocker four-bar in the world xy plane, revolute axes z.

  Link lengths (pin to pin): ground O2-O4 s_g = 0.30 m, crank O2-A a = 0.08 m, coupler A-B
  b = 0.28 m, rocker O4-B c = 0.20 m. Grashof: shortest + longest = 0.08 + 0.30 = 0.38 <
  0.28 + 0.20 = 0.48, and the shortest link is the crank, next to the ground: a crank-rocker.
  Over a crank turn the rocker swings from 90.2 to 138.6 deg (from world +x) and the transmission
  angle stays between 51 and 103 deg.

  Zero configuration (all tree joints at 0): crank along +x, A = (0.08, 0). The coupler and the
  rocker start at the angles that close the loop on the upper branch (B above the ground line),
  computed from the triangle A-B-O4: B = (0.277273, 0.198704), coupler at 0.789013897 rad
  (45.207 deg), rocker at 1.684678691 rad (96.525 deg). The loop therefore closes at zero to
  about 1e-10 m.

  Bars: steel (7850 kg/m^3), 25 mm wide in the plane, 10 mm thick along z, pin to pin long,
  centre of mass at the midpoint; box inertias about the centre of mass
  ixx = m (w^2 + t^2)/12, iyy = m (L^2 + t^2)/12, izz = m (L^2 + w^2)/12.
  Friction: mu = 0.2 with 10 mm pins (friction circle) in all four revolutes.
-->
<robot name="four_bar" xmlns:tribo="urn:tribo:urdf:1">

  <link name="ground"/>

  <!-- Crank: L = 0.08 m, m = 7850 * 0.08 * 0.025 * 0.01 = 0.157 kg. -->
  <link name="crank">
    <inertial>
      <origin xyz="0.04 0 0" rpy="0 0 0"/>
      <mass value="0.157"/>
      <inertia ixx="9.4854e-6" ixy="0" ixz="0" iyy="8.5042e-5" iyz="0" izz="9.1910e-5"/>
    </inertial>
    <visual>
      <origin xyz="0.04 0 0" rpy="0 0 0"/>
      <geometry><box size="0.08 0.025 0.01"/></geometry>
    </visual>
  </link>

  <!-- Coupler: L = 0.28 m, m = 0.5495 kg. -->
  <link name="coupler">
    <inertial>
      <origin xyz="0.14 0 0" rpy="0 0 0"/>
      <mass value="0.5495"/>
      <inertia ixx="3.3199e-5" ixy="0" ixz="0" iyy="3.5946e-3" iyz="0" izz="3.6187e-3"/>
    </inertial>
    <visual>
      <origin xyz="0.14 0 0" rpy="0 0 0"/>
      <geometry><box size="0.28 0.025 0.01"/></geometry>
    </visual>
  </link>

  <!-- Rocker: L = 0.20 m, m = 0.3925 kg. -->
  <link name="rocker">
    <inertial>
      <origin xyz="0.1 0 0" rpy="0 0 0"/>
      <mass value="0.3925"/>
      <inertia ixx="2.3714e-5" ixy="0" ixz="0" iyy="1.3116e-3" iyz="0" izz="1.3288e-3"/>
    </inertial>
    <visual>
      <origin xyz="0.1 0 0" rpy="0 0 0"/>
      <geometry><box size="0.2 0.025 0.01"/></geometry>
    </visual>
  </link>

  <!-- The driven joint: crank angle 0 = crank along +x, pointing at the rocker pivot. -->
  <joint name="crank_joint" type="continuous">
    <parent link="ground"/>
    <child link="crank"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <tribo:friction mu="0.2" pin_radius="0.01" model="friction_circle"/>
  </joint>

  <!-- Crank to coupler at A; turns fully relative to the crank. -->
  <joint name="coupler_joint" type="continuous">
    <parent link="crank"/>
    <child link="coupler"/>
    <origin xyz="0.08 0 0" rpy="0 0 0.789013897"/>
    <axis xyz="0 0 1"/>
    <tribo:friction mu="0.2" pin_radius="0.01" model="friction_circle"/>
  </joint>

  <!-- Ground to rocker at O4; the rocker swings -6.3 .. +42.1 deg about its zero. -->
  <joint name="rocker_joint" type="revolute">
    <parent link="ground"/>
    <child link="rocker"/>
    <origin xyz="0.3 0 0" rpy="0 0 1.684678691"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.5" upper="1.0" effort="1000" velocity="50"/>
    <tribo:friction mu="0.2" pin_radius="0.01" model="friction_circle"/>
  </joint>

  <!-- Coupler to rocker at B: closes the loop. -->
  <tribo:loop_joint name="rocker_pin" type="revolute">
    <parent link="coupler"/>
    <child link="rocker"/>
    <origin xyz="0.28 0 0" rpy="0 0 0"/>
    <tribo:child_origin xyz="0.2 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <tribo:friction mu="0.2" pin_radius="0.01" model="friction_circle"/>
  </tribo:loop_joint>
</robot>
