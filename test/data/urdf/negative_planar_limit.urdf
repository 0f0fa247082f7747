<?xml version="1.0"?>
<robot name="negative_planar_limit">
  <link name="world"/>
  <link name="base">
    <inertial>
      <mass value="10"/>
      <inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <joint name="platform" type="planar">
    <parent link="world"/>
    <child link="base"/>
    <axis xyz="0 0 1"/>
    <limit velocity="-1" effort="100"/>
  </joint>
</robot>
