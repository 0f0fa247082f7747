<?xml version="1.0"?>
<!-- urdfdom 3.0 logs the mass as an error but keeps the link, with 0 kg. -->
<robot name="nan_mass">
  <link name="world"/>
  <link name="arm">
    <inertial>
      <mass value="nan"/>
      <inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <joint name="shoulder" type="revolute">
    <parent link="world"/>
    <child link="arm"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" velocity="1" effort="1"/>
  </joint>
</robot>
