<?xml version="1.0"?>
<!-- A horizontal-axis hub with three flexible blades at 120 degrees (rotor3.toml gives
     the hub radius, precone and pitch of each blade as the root placement on the hub).
     The rotor joint's z axis points along the world x axis (a wind-turbine layout), so
     the blades turn in the world y-z plane and gravity loads them once per turn. -->
<robot name="rotor3">
  <link name="base_link">
    <visual>
      <origin xyz="0 0 -1.5" rpy="0 0 0"/>
      <geometry><cylinder radius="0.3" length="3.0"/></geometry>
      <material name="grey"><color rgba="0.6 0.6 0.6 1"/></material>
    </visual>
  </link>
  <joint name="rotor" type="revolute">
    <parent link="base_link"/>
    <child link="hub"/>
    <origin xyz="0.5 0 0" rpy="0 1.5707963267948966 0"/>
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
