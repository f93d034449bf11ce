<?xml version="1.0"?>
<!--
  vfix retinal microsurgical robot: 6 DOF, SCARA arm + vertical lift + mechanical remote centre
  of motion (RCM) + tool insertion. Units: metres, radians, seconds (URDF / REP-103).

  Source of the chain: the public controller of a Beihang eye robot (GitHub
  changyan100/BeihangEyerobot, kinematics and actuator configuration); the paper's robot (Xiao
  et al., Robot 40(6), 2018, Beihang University) is not described kinematically in the paper.
  Values marked ASSUMED are not in that source and were chosen for vfix; see docs/kinematics.md.

  Frames at q = 0 (base frame: base_link, z up):
    j1 (SCARA shoulder) at the base origin; j2 (elbow) 0.200 m along -y; the lift j3 and the
    RCM joints j4/j5 another 0.499 m along -y, so the remote centre of motion is at
    (0, -0.699, 0) in base_link at q = 0 (it moves with j1, j2, j3; j3 moves it along base z).
    The insertion frame is turned by pi about x, so its +z (the shaft, pointing deeper into the
    eye) is base -z at q = 0: the shaft points down and passes through the RCM.
    tool_tip is 0.015 m beyond the insertion carriage along the shaft: at q = 0 it is at
    (0, -0.699, -0.015), i.e. 15 mm past the RCM; j6 in [-0.0125, 0.0125] puts the tip
    2.5 mm ... 27.5 mm past the RCM (the eye is about 24 mm across).
  Masses/inertias are not modelled (kinematics only); efforts are placeholders (ASSUMED)
  because URDF requires the attribute.
-->
<robot name="retinal_robot">
  <link name="base_link"/>
  <link name="scara_upper_arm"/>
  <link name="scara_forearm"/>
  <link name="lift_carriage"/>
  <link name="rcm_pitch_link"/>
  <link name="rcm_roll_link"/>
  <link name="insertion_carriage"/>
  <link name="tool_tip"/>

  <!-- j1 SCARA shoulder: revolute about base z, at the base origin (source).
       Limits +-1.57 rad (ASSUMED), velocity 0.2 rad/s (ASSUMED). -->
  <joint name="j1" type="revolute">
    <parent link="base_link"/>
    <child link="scara_upper_arm"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.57" upper="1.57" velocity="0.2" effort="10"/>
  </joint>

  <!-- j2 SCARA elbow: revolute about z, 0.200 m from the shoulder along -y (source: link 200 mm).
       Limits +-2.0 rad (ASSUMED), velocity 0.2 rad/s (ASSUMED). -->
  <joint name="j2" type="revolute">
    <parent link="scara_upper_arm"/>
    <child link="scara_forearm"/>
    <origin xyz="0 -0.200 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.0" upper="2.0" velocity="0.2" effort="10"/>
  </joint>

  <!-- j3 vertical lift: prismatic along z, 0.499 m from the elbow along -y (source: elbow to
       RCM 499 mm). Limits +-0.030 m and 0.003 m/s (source: controller soft limits and speed,
       10000 counts/mm). Positive lifts the RCM up (base +z). -->
  <joint name="j3" type="prismatic">
    <parent link="scara_forearm"/>
    <child link="lift_carriage"/>
    <origin xyz="0 -0.499 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.030" upper="0.030" velocity="0.003" effort="50"/>
  </joint>

  <!-- j4 RCM pitch: revolute about y, at the remote centre (source). Limits +-0.52 rad (source:
       controller soft limit; the code allows +-100 deg), velocity 0.209 rad/s = 12 deg/s
       (source, 2500 counts/deg). -->
  <joint name="j4" type="revolute">
    <parent link="lift_carriage"/>
    <child link="rcm_pitch_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.52" upper="0.52" velocity="0.209" effort="5"/>
  </joint>

  <!-- j5 RCM roll: revolute about x, at the same point (source). Range -0.31 ... +0.56 rad
       (source: slider-crank drive, crank 70 mm, given for insertion at zero), velocity about
       0.11 rad/s (source). -->
  <joint name="j5" type="revolute">
    <parent link="rcm_pitch_link"/>
    <child link="rcm_roll_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.31" upper="0.56" velocity="0.11" effort="5"/>
  </joint>

  <!-- j6 tool insertion: prismatic along the tool axis (source). The joint frame is at the RCM
       (ASSUMED: the carriage origin coincides with the RCM at j6 = 0) and turned by pi about x
       so that its +z points down, into the eye; positive insertion = deeper (ASSUMED sign).
       Limits +-0.0125 m, velocity 0.0049 m/s (source: 4096 counts/mm). -->
  <joint name="j6" type="prismatic">
    <parent link="rcm_roll_link"/>
    <child link="insertion_carriage"/>
    <origin xyz="0 0 0" rpy="3.141592653589793 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.0125" upper="0.0125" velocity="0.0049" effort="5"/>
  </joint>

  <!-- Tool tip: fixed, 0.015 m beyond the insertion carriage along the shaft (ASSUMED).
       The shaft is +z of tool_tip, pointing deeper into the eye. -->
  <joint name="tool_tip_joint" type="fixed">
    <parent link="insertion_carriage"/>
    <child link="tool_tip"/>
    <origin xyz="0 0 0.015" rpy="0 0 0"/>
  </joint>
</robot>
