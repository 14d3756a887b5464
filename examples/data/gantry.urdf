<?xml version="1.0"?>
<!-- A 4-DOF gantry (x, y, z prismatic, yaw revolute) carrying the same paddle as the shipped WAM:
     an arm of one's own for examples/03_bring_your_own_urdf.py. Its base hangs 1.5 m above the
     floor; the paddle's frame (end effector "paddle") has its local x axis pointing up, as the
     planner's push-plane projection expects (the paddle upright). -->
<robot name="gantry">
  <material name="grey"><color rgba="0.7 0.7 0.72 1"/></material>
  <material name="dark"><color rgba="0.25 0.25 0.28 1"/></material>
  <link name="frame">
    <inertial><mass value="10"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <link name="carriage_x">
    <inertial><mass value="2"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="x" type="prismatic">
    <parent link="frame"/><child link="carriage_x"/><axis xyz="1 0 0"/>
    <limit lower="0.0" upper="1.0" effort="100" velocity="0.5"/>
  </joint>
  <link name="carriage_y">
    <inertial><mass value="2"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="y" type="prismatic">
    <parent link="carriage_x"/><child link="carriage_y"/><axis xyz="0 1 0"/>
    <limit lower="-0.6" upper="0.6" effort="100" velocity="0.5"/>
  </joint>
  <link name="column">
    <inertial><origin xyz="0 0 0.35"/><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.001" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 0.35"/><geometry><cylinder radius="0.012" length="0.5"/></geometry><material name="grey"/></visual>
    <collision><origin xyz="0 0 0.35"/><geometry><cylinder radius="0.012" length="0.5"/></geometry></collision>
  </link>
  <joint name="z" type="prismatic">
    <parent link="carriage_y"/><child link="column"/><axis xyz="0 0 1"/>
    <limit lower="-1.0" upper="0.0" effort="100" velocity="0.5"/>
  </joint>
  <link name="wrist">
    <inertial><mass value="0.2"/><inertia ixx="0.001" iyy="0.001" izz="0.001" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="yaw" type="revolute">
    <parent link="column"/><child link="wrist"/><axis xyz="0 0 1"/>
    <limit lower="-3.0" upper="3.0" effort="10" velocity="2.0"/>
  </joint>
  <link name="paddle">
    <inertial><mass value="1.2"/><inertia ixx="0.002" iyy="0.003" izz="0.001" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><geometry><box size="0.10 0.04 0.14"/></geometry><material name="dark"/></visual>
    <collision><geometry><box size="0.10 0.04 0.14"/></geometry></collision>
  </link>
  <joint name="paddle_mount" type="fixed">
    <parent link="wrist"/><child link="paddle"/>
    <origin xyz="0 0 0" rpy="0 -1.5707963267948966 0"/>
  </joint>
</robot>
