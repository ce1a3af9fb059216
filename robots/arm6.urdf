<?xml version="1.0"?>
<!--
  arm6: a 6-DoF serial arm of about 20 kg with a 1 m reach, in the proportions of a light
  industrial or collaborative arm: a vertical pan axis, shoulder and elbow pitch axes offset
  sideways, and a three-axis wrist (roll, pitch, roll). All joints at 0 is the arm standing
  straight up.

  Mass properties: each link as a tube or block of aluminium around its motor, a centre of mass
  a little off the link axis, and a few products of inertia (the upper arm's inertial frame is
  tilted 0.02 rad, the flange's turned 0.3 rad about z) so that nothing is aligned by accident.
  They satisfy the triangle inequalities of a rigid body.

  Friction: every joint has a bearing with friction-circle arm from pin_radius (the pan joint's
  from the shoulder's coaxial collision cylinder), an axial (thrust) arm and a bearing span for
  the bending moments, which in a serial arm are the largest loads of the proximal joints. The
  wrist roll also has a constant Coulomb part and viscous damping (URDF <dynamics>).

  The forearm's visual and collision meshes refer to a package that is not shipped: nothing
  needs them (every friction value is tagged or comes from a primitive), so the arm analyses
  without them.
-->
<robot name="arm6" xmlns:tribo="urn:tribo:urdf:1">

  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0.08"/>
      <mass value="4.0"/>
      <inertia ixx="0.0125" ixy="0" ixz="0" iyy="0.0125" iyz="0" izz="0.0128"/>
    </inertial>
  </link>

  <link name="shoulder">
    <inertial>
      <origin xyz="0 0.012 0.06"/>
      <mass value="3.7"/>
      <inertia ixx="0.0103" ixy="0.0001" ixz="0" iyy="0.0101" iyz="-0.0004" izz="0.0067"/>
    </inertial>
    <!-- The pan bearing: coaxial with the pan joint, it gives that joint's pin radius. -->
    <collision>
      <origin xyz="0 0 0.02"/>
      <geometry><cylinder radius="0.045" length="0.08"/></geometry>
    </collision>
  </link>

  <link name="upper_arm">
    <inertial>
      <origin xyz="0.004 0.0 0.21" rpy="0.02 0 0"/>
      <mass value="6.2"/>
      <inertia ixx="0.0950" ixy="0" ixz="0" iyy="0.0950" iyz="0" izz="0.0078"/>
    </inertial>
  </link>

  <link name="forearm">
    <inertial>
      <origin xyz="0 0.005 0.18"/>
      <mass value="2.8"/>
      <inertia ixx="0.0366" ixy="0" ixz="0.0002" iyy="0.0364" iyz="0" izz="0.0023"/>
    </inertial>
    <visual>
      <geometry><mesh filename="package://arm6_description/meshes/forearm.stl"/></geometry>
    </visual>
    <collision>
      <geometry><mesh filename="package://arm6_description/meshes/forearm_collision.stl"/></geometry>
    </collision>
  </link>

  <link name="wrist1">
    <inertial>
      <origin xyz="0 0.02 0.03"/>
      <mass value="1.2"/>
      <inertia ixx="0.0012" ixy="0" ixz="0" iyy="0.0012" iyz="0.0001" izz="0.0009"/>
    </inertial>
  </link>

  <link name="wrist2">
    <inertial>
      <origin xyz="0 0 0.04"/>
      <mass value="1.0"/>
      <inertia ixx="0.0010" ixy="0" ixz="0" iyy="0.0010" iyz="0" izz="0.0007"/>
    </inertial>
  </link>

  <link name="flange">
    <inertial>
      <origin xyz="0.01 0 0.05" rpy="0 0 0.3"/>
      <mass value="0.8"/>
      <inertia ixx="0.0006" ixy="0.00005" ixz="0" iyy="0.0008" iyz="0" izz="0.0005"/>
    </inertial>
  </link>

  <joint name="shoulder_pan" type="revolute">
    <parent link="base_link"/>
    <child link="shoulder"/>
    <origin xyz="0 0 0.16"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14" upper="3.14" effort="150" velocity="2.0"/>
    <tribo:friction mu="0.08" thrust_radius="0.05" bending_arm="0.08"/>
  </joint>

  <joint name="shoulder_lift" type="revolute">
    <parent link="shoulder"/>
    <child link="upper_arm"/>
    <origin xyz="0 0.12 0.10"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.14" upper="3.14" effort="150" velocity="2.0"/>
    <tribo:friction mu="0.08" pin_radius="0.04" thrust_radius="0.045" bending_arm="0.08"/>
  </joint>

  <joint name="elbow" type="revolute">
    <parent link="upper_arm"/>
    <child link="forearm"/>
    <origin xyz="0 -0.10 0.42"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.14" upper="3.14" effort="80" velocity="3.0"/>
    <tribo:friction mu="0.07" pin_radius="0.035" thrust_radius="0.04" bending_arm="0.07"/>
  </joint>

  <joint name="wrist_1" type="revolute">
    <parent link="forearm"/>
    <child link="wrist1"/>
    <origin xyz="0 0 0.39"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14" upper="3.14" effort="28" velocity="3.0"/>
    <dynamics damping="0.05" friction="0.2"/>
    <tribo:friction mu="0.06" pin_radius="0.02" thrust_radius="0.025" bending_arm="0.04"/>
  </joint>

  <joint name="wrist_2" type="revolute">
    <parent link="wrist1"/>
    <child link="wrist2"/>
    <origin xyz="0 0.06 0.06"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.14" upper="3.14" effort="28" velocity="3.0"/>
    <tribo:friction mu="0.06" pin_radius="0.02" thrust_radius="0.025" bending_arm="0.04"/>
  </joint>

  <joint name="wrist_3" type="revolute">
    <parent link="wrist2"/>
    <child link="flange"/>
    <origin xyz="0 0 0.09"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.28" upper="6.28" effort="28" velocity="3.0"/>
    <tribo:friction mu="0.06" pin_radius="0.02" thrust_radius="0.025" bending_arm="0.04"/>
  </joint>
</robot>
