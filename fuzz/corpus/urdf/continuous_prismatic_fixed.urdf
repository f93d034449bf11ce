<?xml version="1.0"?>
<robot name="m"><link name="a"/><link name="b"/><link name="c"/><link name="d"/>
<joint name="c1" type="continuous"><parent link="a"/><child link="b"/><axis xyz="0 1 0"/><limit velocity="2" effort="1"/></joint>
<joint name="p1" type="prismatic"><parent link="b"/><child link="c"/><origin xyz="0.2 0 0" rpy="1.5707963 0 0.3"/><axis xyz="1 0 0"/><limit lower="-0.05" upper="0.05" velocity="0.01" effort="1"/></joint>
<joint name="f1" type="fixed"><parent link="c"/><child link="d"/><origin xyz="0 0 0.015"/></joint></robot>
