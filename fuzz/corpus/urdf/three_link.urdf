<?xml version="1.0"?>
<!--
  vfix planar three-link arm: the mechanism of the paper's line-VF simulation (Xiao et al. 2018,
  section 4.1.3, "a three-link mechanism"). The paper gives no link lengths: the values here are
  ASSUMED (0.30, 0.25, 0.15 m). Three revolute joints about base z; the arm lies in the base x-y
  plane and points along +x at q = 0. Units: metres, radians, seconds.
  Closed form (used by the tests): with c1 = cos q1, c12 = cos(q1 + q2), c123 = cos(q1 + q2 + q3),
    tip = (L1 c1 + L2 c12 + L3 c123,  L1 s1 + L2 s12 + L3 s123,  0),  heading = q1 + q2 + q3.
  Limits +-pi and velocity 1 rad/s are ASSUMED; efforts are placeholders (URDF requires them).
-->
<robot name="three_link">
  <link name="base_link"/>
  <link name="link1"/>
  <link name="link2"/>
  <link name="link3"/>
  <link name="tip"/>

  <!-- j1 at the base origin. -->
  <joint name="j1" type="revolute">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" velocity="1.0" effort="10"/>
  </joint>

  <!-- j2 at the end of link 1: L1 = 0.30 m (ASSUMED). -->
  <joint name="j2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0.30 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" velocity="1.0" effort="10"/>
  </joint>

  <!-- j3 at the end of link 2: L2 = 0.25 m (ASSUMED). -->
  <joint name="j3" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0.25 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" velocity="1.0" effort="10"/>
  </joint>

  <!-- The tip at the end of link 3: L3 = 0.15 m (ASSUMED). -->
  <joint name="tip_joint" type="fixed">
    <parent link="link3"/>
    <child link="tip"/>
    <origin xyz="0.15 0 0" rpy="0 0 0"/>
  </joint>
</robot>
