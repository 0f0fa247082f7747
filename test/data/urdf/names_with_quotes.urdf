<?xml version="1.0"?>
<!-- Names a JSON writer must escape: quotes, backslashes, a tab (tandem eval's test). -->
<robot name="names">
  <link name="world"/>
  <link name="link &quot;a&quot;\b">
    <inertial>
      <mass value="1"/>
      <inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <joint name="joint\&quot;1&#x9;" type="revolute">
    <parent link="world"/>
    <child link="link &quot;a&quot;\b"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" velocity="1" effort="1"/>
  </joint>
</robot>
