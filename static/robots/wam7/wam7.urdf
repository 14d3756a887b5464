<?xml version="1.0"?>
<!--
  Barrett WAM, 7 DOF, with a paddle-like stand-in for the BarrettHand: HERB's arm in
  King et al., ICRA 2015. Written for this project from Barrett's published kinematics
  (standard Denavit-Hartenberg table of the 7-DOF WAM) and joint limits:

     i   a (m)    alpha     d (m)    limits (rad)
     1   0        -pi/2     0        [-2.60, 2.60]
     2   0         pi/2     0        [-2.00, 2.00]
     3   0.045    -pi/2     0.55     [-2.80, 2.80]
     4  -0.045     pi/2     0        [-0.90, 3.10]
     5   0        -pi/2     0.30     [-4.76, 1.24]
     6   0         pi/2     0        [-1.60, 1.60]
     7   0         0        0.06     [-3.00, 3.00]

  URDF link i is DH frame i-1 turned by joint i, so joint i+1's origin is the fixed part
  of DH row i: xyz = (a_i, 0, d_i), rpy = (alpha_i, 0, 0). The shoulder centre (where the
  axes of joints 1 and 2 meet) is 0.346 m above the mounting plate, as on the real arm.

  Collision geometry is primitive only (cylinders with sphere caps, spheres, boxes): fast
  in FCL and with smooth contact normals. Pinocchio's URDF parser rejects <capsule>, so a
  capsule is written as a cylinder plus two spheres. Masses are Barrett's, rounded;
  inertias are those of the collision primitives scaled to those masses (approximate).
-->
<robot name="wam7">
  <material name="wam_white"><color rgba="0.92 0.92 0.90 1"/></material>
  <material name="wam_grey"><color rgba="0.55 0.56 0.58 1"/></material>
  <material name="hand_dark"><color rgba="0.25 0.26 0.28 1"/></material>

  <!-- Mounting plate and base housing. -->
  <link name="wam_base">
    <inertial><origin xyz="0 0 0.05"/><mass value="9.97"/>
      <inertia ixx="0.044" iyy="0.044" izz="0.072" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 0.05"/><geometry><cylinder radius="0.12" length="0.10"/></geometry><material name="wam_grey"/></visual>
    <collision><origin xyz="0 0 0.05"/><geometry><cylinder radius="0.12" length="0.10"/></geometry></collision>
  </link>

  <!-- Shoulder yaw: the turret under the shoulder hub. -->
  <link name="link1">
    <inertial><origin xyz="0 0 -0.18"/><mass value="8.39"/>
      <inertia ixx="0.032" iyy="0.032" izz="0.042" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 -0.183"/><geometry><cylinder radius="0.10" length="0.126"/></geometry><material name="wam_white"/></visual>
    <collision><origin xyz="0 0 -0.183"/><geometry><cylinder radius="0.10" length="0.126"/></geometry></collision>
  </link>
  <joint name="j1" type="revolute">
    <parent link="wam_base"/><child link="link1"/>
    <origin xyz="0 0 0.346" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.6" upper="2.6" effort="60" velocity="2.0"/>
  </joint>

  <!-- Shoulder pitch: the hub. -->
  <link name="link2">
    <inertial><mass value="4.85"/>
      <inertia ixx="0.019" iyy="0.019" izz="0.019" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><geometry><sphere radius="0.10"/></geometry><material name="wam_white"/></visual>
    <collision><geometry><sphere radius="0.10"/></geometry></collision>
  </link>
  <joint name="j2" type="revolute">
    <parent link="link1"/><child link="link2"/>
    <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.0" upper="2.0" effort="60" velocity="2.0"/>
  </joint>

  <!-- Upper arm, along +z of this frame from the shoulder centre to the elbow (0.55 m). -->
  <link name="link3">
    <inertial><origin xyz="0 0 0.32"/><mass value="1.72"/>
      <inertia ixx="0.0155" iyy="0.0155" izz="0.0017" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 0.32"/><geometry><cylinder radius="0.045" length="0.32"/></geometry><material name="wam_white"/></visual>
    <visual><origin xyz="0 0 0.16"/><geometry><sphere radius="0.045"/></geometry><material name="wam_white"/></visual>
    <visual><origin xyz="0 0 0.48"/><geometry><sphere radius="0.045"/></geometry><material name="wam_white"/></visual>
    <collision><origin xyz="0 0 0.32"/><geometry><cylinder radius="0.045" length="0.32"/></geometry></collision>
    <collision><origin xyz="0 0 0.16"/><geometry><sphere radius="0.045"/></geometry></collision>
    <collision><origin xyz="0 0 0.48"/><geometry><sphere radius="0.045"/></geometry></collision>
  </link>
  <joint name="j3" type="revolute">
    <parent link="link2"/><child link="link3"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.8" upper="2.8" effort="45" velocity="2.0"/>
  </joint>

  <!-- Elbow: the hub spanning the two 0.045 m offsets. -->
  <link name="link4">
    <inertial><origin xyz="-0.0225 0 0"/><mass value="2.40"/>
      <inertia ixx="0.0047" iyy="0.0047" izz="0.0047" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="-0.0225 0 0"/><geometry><sphere radius="0.07"/></geometry><material name="wam_grey"/></visual>
    <collision><origin xyz="-0.0225 0 0"/><geometry><sphere radius="0.07"/></geometry></collision>
  </link>
  <joint name="j4" type="revolute">
    <parent link="link3"/><child link="link4"/>
    <origin xyz="0.045 0 0.55" rpy="-1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-0.9" upper="3.1" effort="30" velocity="2.0"/>
  </joint>

  <!-- Forearm, along +z of this frame from the elbow to the wrist centre (0.30 m). -->
  <link name="link5">
    <inertial><origin xyz="0 0 0.155"/><mass value="1.20"/>
      <inertia ixx="0.0032" iyy="0.0032" izz="0.0010" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 0.155"/><geometry><cylinder radius="0.04" length="0.11"/></geometry><material name="wam_white"/></visual>
    <visual><origin xyz="0 0 0.10"/><geometry><sphere radius="0.04"/></geometry><material name="wam_white"/></visual>
    <visual><origin xyz="0 0 0.21"/><geometry><sphere radius="0.04"/></geometry><material name="wam_white"/></visual>
    <collision><origin xyz="0 0 0.155"/><geometry><cylinder radius="0.04" length="0.11"/></geometry></collision>
    <collision><origin xyz="0 0 0.10"/><geometry><sphere radius="0.04"/></geometry></collision>
    <collision><origin xyz="0 0 0.21"/><geometry><sphere radius="0.04"/></geometry></collision>
  </link>
  <joint name="j5" type="revolute">
    <parent link="link4"/><child link="link5"/>
    <origin xyz="-0.045 0 0" rpy="1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-4.76" upper="1.24" effort="10" velocity="2.5"/>
  </joint>

  <!-- Wrist pitch: the wrist centre. -->
  <link name="link6">
    <inertial><mass value="0.42"/>
      <inertia ixx="0.0004" iyy="0.0004" izz="0.0004" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><geometry><sphere radius="0.05"/></geometry><material name="wam_grey"/></visual>
    <collision><geometry><sphere radius="0.05"/></geometry></collision>
  </link>
  <joint name="j6" type="revolute">
    <parent link="link5"/><child link="link6"/>
    <origin xyz="0 0 0.3" rpy="-1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-1.6" upper="1.6" effort="10" velocity="2.5"/>
  </joint>

  <!-- Wrist roll and the flange, 0.06 m beyond the wrist centre along +z. -->
  <link name="link7">
    <inertial><origin xyz="0 0 0.045"/><mass value="0.07"/>
      <inertia ixx="0.00004" iyy="0.00004" izz="0.00006" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 0.045"/><geometry><cylinder radius="0.04" length="0.03"/></geometry><material name="wam_grey"/></visual>
    <collision><origin xyz="0 0 0.045"/><geometry><cylinder radius="0.04" length="0.03"/></geometry></collision>
  </link>
  <joint name="j7" type="revolute">
    <parent link="link6"/><child link="link7"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3.0" upper="3.0" effort="5" velocity="3.0"/>
  </joint>

  <!-- The hand: a 0.14 m long, 0.10 m wide, 0.04 m thick paddle on the flange. Its frame is
       at the paddle's centre, 0.13 m from the wrist centre: the end-effector point that the
       planner holds on the push plane. -->
  <link name="hand">
    <inertial><mass value="1.20"/>
      <inertia ixx="0.0021" iyy="0.0030" izz="0.0012" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><geometry><box size="0.10 0.04 0.14"/></geometry><material name="hand_dark"/></visual>
    <collision><geometry><box size="0.10 0.04 0.14"/></geometry></collision>
  </link>
  <joint name="hand_mount" type="fixed">
    <parent link="link7"/><child link="hand"/>
    <origin xyz="0 0 0.13" rpy="0 0 0"/>
  </joint>
</robot>
