<?xml version="1.0"?>
<!-- One revolute hub carrying one flexible beam: the paper's planar rotating beam
     (Zohoor & Kakavand 2012, Sec. 4) and Kane, Ryan & Banerjee's spin-up beam.
     The beam is a flexlink link (hub_beam.toml); the URDF holds the hub, the frame
     that carries the beam's root, and a massless placeholder visual of the rigid beam. -->
<robot name="hub_beam">
  <link name="base_link">
    <visual>
      <geometry><cylinder radius="0.35" length="0.2"/></geometry>
      <material name="grey"><color rgba="0.5 0.5 0.5 1"/></material>
    </visual>
  </link>
  <joint name="hub_joint" type="revolute">
    <parent link="base_link"/>
    <child link="hub_link"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="1e6" velocity="1e3" lower="-1e9" upper="1e9"/>
  </joint>
  <link name="hub_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="5.0"/>
      <inertia ixx="0.2" ixy="0" ixz="0" iyy="0.2" iyz="0" izz="0.3"/>
    </inertial>
    <visual>
      <geometry><cylinder radius="0.3" length="0.1"/></geometry>
      <material name="steel"><color rgba="0.7 0.7 0.75 1"/></material>
    </visual>
  </link>
  <joint name="beam_mount" type="fixed">
    <parent link="hub_link"/>
    <child link="beam_link"/>
    <origin xyz="0.3 0 0" rpy="0 0 0"/>
  </joint>
  <!-- the rigid stand-in for the flexible beam: no inertial (flexlink carries the beam) -->
  <link name="beam_link">
    <visual>
      <origin xyz="5.0 0 0" rpy="0 1.5707963 0"/>
      <geometry><cylinder radius="0.02" length="10.0"/></geometry>
      <material name="blue"><color rgba="0.2 0.4 0.9 1"/></material>
    </visual>
  </link>
</robot>
