<?xml version="1.0"?>
<!-- A hub with three flexible blades at 120 degrees (rotor3.toml gives the hub radius,
     precone and pitch of each blade as the root placement on the hub). -->
<robot name="rotor3">
  <link name="base_link">
    <visual>
      <origin xyz="0 0 -1.0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.3" length="2.0"/></geometry>
      <material name="grey"><color rgba="0.6 0.6 0.6 1"/></material>
    </visual>
  </link>
  <joint name="rotor" type="revolute">
    <parent link="base_link"/>
    <child link="hub"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="1e7" velocity="100" lower="-1e9" upper="1e9"/>
  </joint>
  <link name="hub">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="200.0"/>
      <inertia ixx="20" ixy="0" ixz="0" iyy="20" iyz="0" izz="30"/>
    </inertial>
    <visual>
      <geometry><sphere radius="0.6"/></geometry>
      <material name="white"><color rgba="0.9 0.9 0.9 1"/></material>
    </visual>
  </link>
</robot>
