<?xml version="1.0"?>
<!-- Invalid on purpose (tests): joint 'elbow' has lower > upper, which urdfdom accepts. -->
<robot name="lower_above_upper">
  <link name="base"/>
  <link name="upper_arm"/>
  <link name="forearm"/>
  <joint name="shoulder" type="revolute">
    <parent link="base"/>
    <child link="upper_arm"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" velocity="1" effort="1"/>
  </joint>
  <joint name="elbow" type="revolute">
    <parent link="upper_arm"/>
    <child link="forearm"/>
    <origin xyz="0.3 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0.2" upper="0.1" velocity="1" effort="1"/>
  </joint>
</robot>
