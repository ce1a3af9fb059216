<?xml version="1.0"?>
<!--
  The slider-crank of the paper "A new solution for mechanisms including Coulomb friction" (1990),
  Fig. 3 and Table 1, in SI units. See robots/README.md for the choices the paper leaves open.

  Planar, in the world xy plane; every revolute axis is z. Crank angle 0 (all tree joints at 0) is
  top dead centre: the crank points along +x at the piston, and the loop closes exactly there
  (0.0762 + 0.286 = 0.3622). Positive crank speed turns the crank anticlockwise about +z.

  Table 1: body 1 crank 2.26 kg, 54.4 kg cm^2, 7.62 cm; body 2 rod 3.36 kg, 480 kg cm^2, 28.6 cm;
  body 3 piston 2.72 kg, 50 kg cm^2, 10 cm. The moments of inertia are izz, about the centre of
  mass. Pins of radius 2.5 cm; mu = 0.3 in all four joints (paper, Fig. 5).

  No <collision> elements on purpose: pin radii are given in the tags, and a collision shape on
  the piston would make the analyser derive a prismatic reaction_arm, which the paper (friction
  mu*|Fn|) does not use.
-->
<robot name="slider_crank" xmlns:tribo="urn:tribo:urdf:1">

  <!-- The frame: engine block with the main bearing at its origin and the cylinder along +x. -->
  <link name="ground"/>

  <!-- Crank frame at the main bearing, crank along +x, centre of mass at its midpoint.
       Out-of-plane inertias: a bar along x, so iyy = izz, and ixx = m rho^2 / 2 of a round
       section of radius rho = 2.5 cm (the pin radius): 2.26 * 0.025^2 / 2 = 7.0625e-4. -->
  <link name="crank">
    <inertial>
      <origin xyz="0.0381 0 0" rpy="0 0 0"/>
      <mass value="2.26"/>
      <inertia ixx="7.0625e-4" ixy="0" ixz="0" iyy="0.00544" iyz="0" izz="0.00544"/>
    </inertial>
    <visual>
      <origin xyz="0.0381 0 0" rpy="0 0 0"/>
      <geometry><box size="0.0762 0.03 0.02"/></geometry>
    </visual>
  </link>

  <!-- Connecting rod, frame at the crank pin, rod along +x, centre of mass at its midpoint.
       Out-of-plane inertias as for the crank: iyy = izz, ixx = 3.36 * 0.025^2 / 2 = 1.05e-3. -->
  <link name="rod">
    <inertial>
      <origin xyz="0.143 0 0" rpy="0 0 0"/>
      <mass value="3.36"/>
      <inertia ixx="1.05e-3" ixy="0" ixz="0" iyy="0.048" iyz="0" izz="0.048"/>
    </inertial>
    <visual>
      <origin xyz="0.143 0 0" rpy="0 0 0"/>
      <geometry><box size="0.286 0.025 0.015"/></geometry>
    </visual>
  </link>

  <!-- Piston, frame and centre of mass at the piston pin. A cylinder along x (the bore) of
       30 cm^2 crown, radius rho = sqrt(0.003/pi) = 0.030902 m, 10 cm long: symmetric about x, so
       iyy = izz = Table 1's 0.005, and ixx = m rho^2 / 2 = 2.72 * 0.003 / pi / 2 = 1.2987e-3. -->
  <link name="piston">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="2.72"/>
      <inertia ixx="1.2987e-3" ixy="0" ixz="0" iyy="0.005" iyz="0" izz="0.005"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.030902" length="0.1"/></geometry>
    </visual>
  </link>

  <!-- Main bearing: the driven joint. -->
  <joint name="crank_joint" type="continuous">
    <parent link="ground"/>
    <child link="crank"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <tribo:friction mu="0.3" pin_radius="0.025" model="friction_circle"/>
  </joint>

  <!-- Crank pin (big end of the rod). -->
  <joint name="crank_pin" type="continuous">
    <parent link="crank"/>
    <child link="rod"/>
    <origin xyz="0.0762 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <tribo:friction mu="0.3" pin_radius="0.025" model="friction_circle"/>
  </joint>

  <!-- Piston in the cylinder; q = 0 at top dead centre, q in [-2r, 0] = [-0.1524, 0] m. -->
  <joint name="slider" type="prismatic">
    <parent link="ground"/>
    <child link="piston"/>
    <origin xyz="0.3622 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.16" upper="0.005" effort="100000" velocity="30"/>
    <tribo:friction mu="0.3"/>
  </joint>

  <!-- Piston pin (small end of the rod): closes the loop. -->
  <tribo:loop_joint name="piston_pin" type="revolute">
    <parent link="rod"/>
    <child link="piston"/>
    <origin xyz="0.286 0 0" rpy="0 0 0"/>
    <tribo:child_origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <tribo:friction mu="0.3" pin_radius="0.025" model="friction_circle"/>
  </tribo:loop_joint>
</robot>
