<?xml version="1.0"?>
<!--
  A spatial crank-rocker (RSUR): a crank turning about the world z axis drives, through a coupler
  with a ball joint at the crank pin and a universal joint at the rocker, a rocker turning about
  the world x axis. The axes of the input and output are skew (crossed at 90°, 0.22 m apart along
  y, 0.12 m along z), so the mechanism is not planar and tribo chooses the spatial model.

  Why a universal joint and not a second ball (RSSR): with balls at both ends the coupler could
  spin about its own axis, a second, idle degree of freedom that no drive can prescribe. The
  universal joint is two revolute joints with perpendicular axes through one point, joined by a
  massless cross: the revolute `u_coupler` about an axis fixed in the coupler (perpendicular to
  it), and the loop joint `u_rocker` about an axis fixed in the rocker (parallel to the rocker's
  pivot). Degrees of freedom: 4 bodies × 6 − (5 + 3 + 5 + 5 + 5) = 1, the crank angle.

  Dimensions: crank 60 mm, coupler 260 mm, rocker 100 mm; rocker pivot at (0.03, 0.22, 0.12) m.
  The configuration written here (all tree joints at 0) closes the loop to within 0.1 mm: the
  crank along +x, the rocker at −68.38° about x from +y. Over a crank turn the rocker swings
  between about −103° and −28° (a crank-rocker on the branch nearest the written pose).

  Inertias: slender rods of round section (crank ρ = 10 mm, coupler ρ = 8 mm, rocker ρ = 10 mm),
  I = (mL²/12 + mρ²/4)(1 − uuᵀ) + (mρ²/2)uuᵀ about the centre of mass, u along the rod, written
  in the link frames (which are parallel to the world at the reference), so the coupler's and the
  rocker's have products of inertia.

  Friction: every joint has some. The crank and rocker bearings carry axial and bending loads (a
  spatial linkage loads its bearings out of their planes), so they have thrust_radius and
  bending_arm; the ball joint has ball_radius; the universal joint's pins are small journals.
-->
<robot name="rsur" xmlns:tribo="urn:tribo:urdf:1">

  <link name="ground"/>

  <!-- Crank: frame at the main bearing, along +x, 60 mm; 0.8 kg. -->
  <link name="crank">
    <inertial>
      <origin xyz="0.03 0 0"/>
      <mass value="0.8"/>
      <inertia ixx="4.0e-5" ixy="0" ixz="0" iyy="2.6e-4" iyz="0" izz="2.6e-4"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0"/>
      <geometry><cylinder radius="0.02" length="0.04"/></geometry>
    </collision>
  </link>

  <!-- Coupler: frame at the ball (the crank pin), the rod to the universal joint at
       (-0.03, 0.2568, 0.0270) in its frame, 260 mm; 0.5 kg. -->
  <link name="coupler">
    <inertial>
      <origin xyz="-0.015 0.1284 0.0135"/>
      <mass value="0.5"/>
      <inertia ixx="2.787e-3" ixy="3.201e-4" ixz="3.370e-5" iyy="8.376e-5" iyz="-2.885e-4" izz="2.794e-3"/>
    </inertial>
  </link>

  <!-- The universal joint's cross: a massless frame. -->
  <link name="cross"/>

  <!-- Rocker: frame at its pivot, the arm to the universal joint at (0, 0.0368, -0.0930), 100 mm;
       0.6 kg. -->
  <link name="rocker">
    <inertial>
      <origin xyz="0 0.0184 -0.0465"/>
      <mass value="0.6"/>
      <inertia ixx="5.150e-4" ixy="0" ixz="0" iyy="4.492e-4" iyz="1.661e-4" izz="9.584e-5"/>
    </inertial>
  </link>

  <!-- The driven crank bearing. Its pin radius comes from the crank's collision cylinder. -->
  <joint name="crank_joint" type="continuous">
    <parent link="ground"/>
    <child link="crank"/>
    <origin xyz="0 0 0"/>
    <axis xyz="0 0 1"/>
    <tribo:friction mu="0.1" thrust_radius="0.025" bending_arm="0.05"/>
  </joint>

  <!-- The ball joint at the crank pin. -->
  <joint name="ball" type="spherical">
    <parent link="crank"/>
    <child link="coupler"/>
    <origin xyz="0.06 0 0"/>
    <tribo:friction mu="0.1" ball_radius="0.012"/>
  </joint>

  <!-- The universal joint, coupler side: axis perpendicular to the coupler and to x. -->
  <joint name="u_coupler" type="continuous">
    <parent link="coupler"/>
    <child link="cross"/>
    <origin xyz="-0.03 0.2568 0.0270"/>
    <axis xyz="0 0.1047 -0.9945"/>
    <tribo:friction mu="0.08" pin_radius="0.006"/>
  </joint>

  <!-- The rocker bearing, about the world x axis. -->
  <joint name="rocker_joint" type="revolute">
    <parent link="ground"/>
    <child link="rocker"/>
    <origin xyz="0.03 0.22 0.12"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.1" upper="3.1" effort="100" velocity="50"/>
    <tribo:friction mu="0.1" pin_radius="0.015" thrust_radius="0.02" bending_arm="0.04"/>
  </joint>

  <!-- The universal joint, rocker side: closes the loop. -->
  <tribo:loop_joint name="u_rocker" type="revolute">
    <parent link="cross"/>
    <child link="rocker"/>
    <origin xyz="0 0 0"/>
    <tribo:child_origin xyz="0 0.0368 -0.0930"/>
    <axis xyz="1 0 0"/>
    <tribo:friction mu="0.08" pin_radius="0.006"/>
  </tribo:loop_joint>
</robot>
