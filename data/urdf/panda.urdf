<?xml version="1.0"?>
<!--
  Franka Emika Panda, 7 DOF, kinematics only, written from the published modified (Craig) DH
  parameters of the Franka documentation:
    a     = [0, 0, 0, 0.0825, -0.0825, 0, 0.088] m        (a_{i-1})
    d     = [0.333, 0, 0.316, 0, 0.384, 0, 0] m           (d_i)
    alpha = [0, -pi/2, pi/2, pi/2, -pi/2, pi/2, pi/2] rad  (alpha_{i-1})
    flange: d = 0.107 m.
  A modified-DH step RotX(alpha) TransX(a) RotZ(theta) TransZ(d) becomes the URDF origin
  xyz = (a, -d sin(alpha), d cos(alpha)), rpy = (alpha, 0, 0), followed by the joint's motion about
  (or, prismatic, along) z. Position limits q_min/q_max and velocity limits (2.175 rad/s joints
  1-4, 2.61 rad/s joints 5-7) from the same source. Efforts (87 / 12 N m) are the Franka
  datasheet torque limits, unused by vfix.
  tool_tip: 0.1 m beyond the flange along the flange z axis (ASSUMED: a straight tool).
  Units: metres, radians, seconds.
-->
<robot name="panda">
  <link name="panda_link0"/>
  <link name="panda_link1"/>
  <link name="panda_link2"/>
  <link name="panda_link3"/>
  <link name="panda_link4"/>
  <link name="panda_link5"/>
  <link name="panda_link6"/>
  <link name="panda_link7"/>
  <link name="panda_link8"/>
  <link name="tool_tip"/>

  <!-- joint 1: a = 0, alpha = 0, d = 0.333. -->
  <joint name="panda_joint1" type="revolute">
    <parent link="panda_link0"/>
    <child link="panda_link1"/>
    <origin xyz="0 0 0.333" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" velocity="2.175" effort="87"/>
  </joint>

  <!-- joint 2: a = 0, alpha = -pi/2, d = 0. -->
  <joint name="panda_joint2" type="revolute">
    <parent link="panda_link1"/>
    <child link="panda_link2"/>
    <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.7628" upper="1.7628" velocity="2.175" effort="87"/>
  </joint>

  <!-- joint 3: a = 0, alpha = pi/2, d = 0.316. -->
  <joint name="panda_joint3" type="revolute">
    <parent link="panda_link2"/>
    <child link="panda_link3"/>
    <origin xyz="0 -0.316 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" velocity="2.175" effort="87"/>
  </joint>

  <!-- joint 4: a = 0.0825, alpha = pi/2, d = 0. -->
  <joint name="panda_joint4" type="revolute">
    <parent link="panda_link3"/>
    <child link="panda_link4"/>
    <origin xyz="0.0825 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0718" upper="-0.0698" velocity="2.175" effort="87"/>
  </joint>

  <!-- joint 5: a = -0.0825, alpha = -pi/2, d = 0.384. -->
  <joint name="panda_joint5" type="revolute">
    <parent link="panda_link4"/>
    <child link="panda_link5"/>
    <origin xyz="-0.0825 0.384 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" velocity="2.61" effort="12"/>
  </joint>

  <!-- joint 6: a = 0, alpha = pi/2, d = 0. -->
  <joint name="panda_joint6" type="revolute">
    <parent link="panda_link5"/>
    <child link="panda_link6"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.0175" upper="3.7525" velocity="2.61" effort="12"/>
  </joint>

  <!-- joint 7: a = 0.088, alpha = pi/2, d = 0. -->
  <joint name="panda_joint7" type="revolute">
    <parent link="panda_link6"/>
    <child link="panda_link7"/>
    <origin xyz="0.088 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" velocity="2.61" effort="12"/>
  </joint>

  <!-- The flange: d = 0.107 m along joint 7's z (source). -->
  <joint name="panda_joint8" type="fixed">
    <parent link="panda_link7"/>
    <child link="panda_link8"/>
    <origin xyz="0 0 0.107" rpy="0 0 0"/>
  </joint>

  <!-- The tool tip: 0.1 m beyond the flange (ASSUMED). -->
  <joint name="tool_tip_joint" type="fixed">
    <parent link="panda_link8"/>
    <child link="tool_tip"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
  </joint>
</robot>
