<?xml version="1.0"?>
<!-- Invalid on purpose (tests) when the chain base -> tool passes the floating joint 'mount';
     valid for the chain mount_plate -> tool. -->
<robot name="floating_on_chain">
  <link name="base"/>
  <link name="mount_plate"/>
  <link name="tool"/>
  <joint name="mount" type="floating">
    <parent link="base"/>
    <child link="mount_plate"/>
  </joint>
  <joint name="spin" type="continuous">
    <parent link="mount_plate"/>
    <child link="tool"/>
    <axis xyz="0 0 1"/>
    <limit velocity="2" effort="1"/>
  </joint>
</robot>
