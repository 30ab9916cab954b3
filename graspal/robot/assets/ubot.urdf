<?xml version="1.0"?>
<!-- uBot-6-like bimanual robot for graspal: fixed torso, two 3-joint arms with paddle hands
     kept level by a slaved 2-joint wrist, a tilting head carrying a depth camera.
     Robot frame = this base_link frame: origin on the ground plane under the torso,
     x forward, y left, z up. Shoulders at (0, ±0.36, 0.55) m, upper arm and forearm 0.36 m each,
     paddles 0.10 × 0.04 × 0.12 m, head tilt axis at z = 0.80 m. Servo gains and the home posture:
     graspal/backends/pybullet/robot.py. -->
<robot name="ubot">
  <link name="base_link">
    <inertial><origin xyz="0 0 0.3"/><mass value="20.0"/><inertia ixx="1.00000" ixy="0" ixz="0" iyy="1.00000" iyz="0" izz="1.00000"/></inertial>
    <visual><origin xyz="-0.03 0 0.06"/><geometry><box size="0.28 0.3 0.12"/></geometry><material name="dark"><color rgba="0.25 0.25 0.3 1"/></material></visual>
    <collision><origin xyz="-0.03 0 0.06"/><geometry><box size="0.28 0.3 0.12"/></geometry></collision>
    <visual><origin xyz="-0.03 0 0.335"/><geometry><box size="0.16 0.26 0.43"/></geometry><material name="grey"><color rgba="0.6 0.6 0.65 1"/></material></visual>
    <collision><origin xyz="-0.03 0 0.335"/><geometry><box size="0.16 0.26 0.43"/></geometry></collision>
    <visual><origin xyz="0 0 0.55"/><geometry><box size="0.08 0.72 0.05"/></geometry><material name="grey"><color rgba="0.6 0.6 0.65 1"/></material></visual>
    <collision><origin xyz="0 0 0.55"/><geometry><box size="0.08 0.72 0.05"/></geometry></collision>
    <visual><origin xyz="0 0 0.68"/><geometry><box size="0.05 0.05 0.22"/></geometry><material name="grey"><color rgba="0.6 0.6 0.65 1"/></material></visual>
  </link>
  <joint name="head_tilt" type="revolute">
    <parent link="base_link"/><child link="head"/>
    <origin xyz="0.0 0 0.80"/><axis xyz="0 1 0"/>
    <limit lower="0.0" upper="1.4" effort="20.0" velocity="6.0"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <link name="head">
    <inertial><origin xyz="0 0 0"/><mass value="0.3"/><inertia ixx="0.00100" ixy="0" ixz="0" iyy="0.00100" iyz="0" izz="0.00100"/></inertial>
    <visual><origin xyz="0.02 0 0.04"/><geometry><box size="0.08 0.16 0.06"/></geometry><material name="dark"><color rgba="0.2 0.2 0.2 1"/></material></visual>
    <collision><origin xyz="0.02 0 0.04"/><geometry><box size="0.08 0.16 0.06"/></geometry></collision>
  </link>
  <joint name="camera_mount" type="fixed"><parent link="head"/><child link="camera"/><origin xyz="0.07 0 0.04"/></joint>
  <link name="camera">
    <inertial><origin xyz="0 0 0"/><mass value="0.01"/><inertia ixx="0.00001" ixy="0" ixz="0" iyy="0.00001" iyz="0" izz="0.00001"/></inertial>
  </link>
  <joint name="l_shoulder_roll" type="revolute">
    <parent link="base_link"/><child link="l_shoulder"/>
    <origin xyz="0 0.36 0.55"/><axis xyz="1 0 0"/>
    <limit lower="-1.75" upper="1.75" effort="40.0" velocity="6.0"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <link name="l_shoulder">
    <inertial><origin xyz="0 0 0"/><mass value="0.2"/><inertia ixx="0.00020" ixy="0" ixz="0" iyy="0.00020" iyz="0" izz="0.00020"/></inertial>
    <visual><geometry><sphere radius="0.045"/></geometry><material name="dark"><color rgba="0.25 0.25 0.3 1"/></material></visual>
  </link>
  <joint name="l_shoulder_pitch" type="revolute">
    <parent link="l_shoulder"/><child link="l_upper_arm"/>
    <origin xyz="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-1.6" upper="2.0" effort="40.0" velocity="6.0"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <link name="l_upper_arm">
    <inertial><origin xyz="0.18 0 0"/><mass value="0.5"/><inertia ixx="0.00040" ixy="0" ixz="0" iyy="0.00550" iyz="0" izz="0.00550"/></inertial>
    <visual><origin xyz="0.18 0 0" rpy="0 1.5707963 0"/><geometry><cylinder radius="0.025" length="0.36"/></geometry><material name="arm"><color rgba="0.85 0.85 0.9 1"/></material></visual>
    <collision><origin xyz="0.155 0 0" rpy="0 1.5707963 0"/><geometry><cylinder radius="0.025" length="0.31"/></geometry></collision>
  </link>
  <joint name="l_elbow" type="revolute">
    <parent link="l_upper_arm"/><child link="l_forearm"/>
    <origin xyz="0.36 0 0"/><axis xyz="0 1 0"/>
    <limit lower="0.0" upper="2.7" effort="30.0" velocity="6.0"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <link name="l_forearm">
    <inertial><origin xyz="0.18 0 0"/><mass value="0.4"/><inertia ixx="0.00030" ixy="0" ixz="0" iyy="0.00440" iyz="0" izz="0.00440"/></inertial>
    <visual><origin xyz="0.18 0 0" rpy="0 1.5707963 0"/><geometry><cylinder radius="0.018" length="0.36"/></geometry><material name="arm"><color rgba="0.85 0.85 0.9 1"/></material></visual>
    <collision><origin xyz="0.155 0 0" rpy="0 1.5707963 0"/><geometry><cylinder radius="0.018" length="0.31"/></geometry></collision>
  </link>
  <joint name="l_wrist_pitch" type="revolute">
    <parent link="l_forearm"/><child link="l_wrist"/>
    <origin xyz="0.36 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-4.5" upper="4.5" effort="10.0" velocity="6.0"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <link name="l_wrist">
    <inertial><origin xyz="0 0 0"/><mass value="0.05"/><inertia ixx="0.00001" ixy="0" ixz="0" iyy="0.00001" iyz="0" izz="0.00001"/></inertial>
  </link>
  <joint name="l_wrist_roll" type="revolute">
    <parent link="l_wrist"/><child link="l_hand"/>
    <origin xyz="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-2.0" upper="2.0" effort="10.0" velocity="6.0"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <link name="l_hand">
    <inertial><origin xyz="0 0 0"/><mass value="0.2"/><inertia ixx="0.00030" ixy="0" ixz="0" iyy="0.00040" iyz="0" izz="0.00030"/></inertial>
    <visual><origin xyz="0 0 0"/><geometry><box size="0.1 0.04 0.12"/></geometry><material name="pad"><color rgba="0.9 0.5 0.1 1"/></material></visual>
    <collision><origin xyz="0 0 0"/><geometry><box size="0.1 0.04 0.12"/></geometry></collision>
  </link>
  <joint name="r_shoulder_roll" type="revolute">
    <parent link="base_link"/><child link="r_shoulder"/>
    <origin xyz="0 -0.36 0.55"/><axis xyz="1 0 0"/>
    <limit lower="-1.75" upper="1.75" effort="40.0" velocity="6.0"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <link name="r_shoulder">
    <inertial><origin xyz="0 0 0"/><mass value="0.2"/><inertia ixx="0.00020" ixy="0" ixz="0" iyy="0.00020" iyz="0" izz="0.00020"/></inertial>
    <visual><geometry><sphere radius="0.045"/></geometry><material name="dark"><color rgba="0.25 0.25 0.3 1"/></material></visual>
  </link>
  <joint name="r_shoulder_pitch" type="revolute">
    <parent link="r_shoulder"/><child link="r_upper_arm"/>
    <origin xyz="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-1.6" upper="2.0" effort="40.0" velocity="6.0"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <link name="r_upper_arm">
    <inertial><origin xyz="0.18 0 0"/><mass value="0.5"/><inertia ixx="0.00040" ixy="0" ixz="0" iyy="0.00550" iyz="0" izz="0.00550"/></inertial>
    <visual><origin xyz="0.18 0 0" rpy="0 1.5707963 0"/><geometry><cylinder radius="0.025" length="0.36"/></geometry><material name="arm"><color rgba="0.85 0.85 0.9 1"/></material></visual>
    <collision><origin xyz="0.155 0 0" rpy="0 1.5707963 0"/><geometry><cylinder radius="0.025" length="0.31"/></geometry></collision>
  </link>
  <joint name="r_elbow" type="revolute">
    <parent link="r_upper_arm"/><child link="r_forearm"/>
    <origin xyz="0.36 0 0"/><axis xyz="0 1 0"/>
    <limit lower="0.0" upper="2.7" effort="30.0" velocity="6.0"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <link name="r_forearm">
    <inertial><origin xyz="0.18 0 0"/><mass value="0.4"/><inertia ixx="0.00030" ixy="0" ixz="0" iyy="0.00440" iyz="0" izz="0.00440"/></inertial>
    <visual><origin xyz="0.18 0 0" rpy="0 1.5707963 0"/><geometry><cylinder radius="0.018" length="0.36"/></geometry><material name="arm"><color rgba="0.85 0.85 0.9 1"/></material></visual>
    <collision><origin xyz="0.155 0 0" rpy="0 1.5707963 0"/><geometry><cylinder radius="0.018" length="0.31"/></geometry></collision>
  </link>
  <joint name="r_wrist_pitch" type="revolute">
    <parent link="r_forearm"/><child link="r_wrist"/>
    <origin xyz="0.36 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-4.5" upper="4.5" effort="10.0" velocity="6.0"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <link name="r_wrist">
    <inertial><origin xyz="0 0 0"/><mass value="0.05"/><inertia ixx="0.00001" ixy="0" ixz="0" iyy="0.00001" iyz="0" izz="0.00001"/></inertial>
  </link>
  <joint name="r_wrist_roll" type="revolute">
    <parent link="r_wrist"/><child link="r_hand"/>
    <origin xyz="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-2.0" upper="2.0" effort="10.0" velocity="6.0"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <link name="r_hand">
    <inertial><origin xyz="0 0 0"/><mass value="0.2"/><inertia ixx="0.00030" ixy="0" ixz="0" iyy="0.00040" iyz="0" izz="0.00030"/></inertial>
    <visual><origin xyz="0 0 0"/><geometry><box size="0.1 0.04 0.12"/></geometry><material name="pad"><color rgba="0.9 0.5 0.1 1"/></material></visual>
    <collision><origin xyz="0 0 0"/><geometry><box size="0.1 0.04 0.12"/></geometry></collision>
  </link>
</robot>
