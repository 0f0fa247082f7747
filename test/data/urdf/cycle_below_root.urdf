<?xml version="1.0"?>
<!-- b is the child of a and of c, c of b: a cycle below the root, which urdfdom accepts. -->
<robot name="cycle">
  <link name="world"/>
  <link name="a"/>
  <link name="b"/>
  <link name="c"/>
  <joint name="j0" type="fixed"><parent link="world"/><child link="a"/></joint>
  <joint name="j1" type="fixed"><parent link="a"/><child link="b"/></joint>
  <joint name="j2" type="fixed"><parent link="b"/><child link="c"/></joint>
  <joint name="j3" type="fixed"><parent link="c"/><child link="b"/></joint>
</robot>
