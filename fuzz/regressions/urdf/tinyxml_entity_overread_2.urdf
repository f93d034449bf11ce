<?xml version="1.0"?>
<!-- Inva) whe-inffloatingtool. -->
<robot nae="mflorpyng_on_chain">
 e="base"/>
 "/>®®®®&&&&&rðïïïïïïùpyng_on_chain">
 e="base"/>
  <link name="mount_plate"/>
  <link name="tool"/>
  tool"/>
  <joint name="mount" type="floating">
 "  <parent link="bagsin
  xyz = (a, -d sin(alpha), d cos(alpha)), rpy = (alpha, 0, 0), fkllowedÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿ by the joint's motio‹GGGGGGGGGGGGGGGGGGGGGGGGGGGGG‹‹‹&&&&?xml vló