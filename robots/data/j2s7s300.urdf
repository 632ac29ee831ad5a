<?xml version="1.0"?>
<!--
Kinova Jaco2 7-DOF spherical wrist, 3 fingers (j2s7s300). Generated with xacro 2.1.1 from kinova_description/urdf/j2s7s300_standalone.xacro of github.com/Kinovarobotics/kinova-ros (commit 924781d3dfe241b2b94b3c72a804b80d3658cf02, 2023-02-01), BSD-3-Clause, Copyright (c) 2017 Kinova Robotics inc. (LICENSE.kinova-ros). Modified by taskqp: meshes replaced by primitive shapes, transmission/gazebo tags removed (robots/data/simplify_urdf.py); kinematics, limits and inertials unchanged.
-->
<robot name="j2s7s300">
  <material name="taskqp_grey">
    <color rgba="0.55 0.57 0.6 1" />
  </material>
  <link name="root">
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0" />
      <geometry>
        <sphere radius="0.04" />
      </geometry>
    </collision>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0" />
      <geometry>
        <sphere radius="0.04" />
      </geometry>
      <material name="taskqp_grey" />
    </visual>
  </link>
  <link name="world">
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0" />
      <geometry>
        <sphere radius="0.04" />
      </geometry>
    </collision>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0" />
      <geometry>
        <sphere radius="0.04" />
      </geometry>
      <material name="taskqp_grey" />
    </visual>
  </link>
  <joint name="connect_root_and_world" type="fixed">
    <child link="root" />
    <parent link="world" />
    <origin rpy="0 0 0" xyz="0 0 0" />
  </joint>
  <link name="j2s7s300_link_base">
    <inertial>
      <mass value="0.46784" />
      <origin rpy="0 0 0" xyz="0 0 0.1255" />
      <inertia ixx="0.000951270861568" ixy="0" ixz="0" iyy="0.000951270861568" iyz="0" izz="0.00037427200000000004" />
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0" />
      <geometry>
        <sphere radius="0.04" />
      </geometry>
    </collision>
    <collision>
      <origin xyz="0 0 0.078375" rpy="0 0 0" />
      <geometry>
        <cylinder radius="0.04" length="0.15675" />
      </geometry>
    </collision>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0" />
      <geometry>
        <sphere radius="0.04" />
      </geometry>
      <material name="taskqp_grey" />
    </visual>
    <visual>
      <origin xyz="0 0 0.078375" rpy="0 0 0" />
      <geometry>
        <cylinder radius="0.04" length="0.15675" />
      </geometry>
      <material name="taskqp_grey" />
    </visual>
  </link>
  <joint name="j2s7s300_joint_base" type="fixed">
    <parent link="root" />
    <child link="j2s7s300_link_base" />
    <axis xyz="0 0 0" />
    <origin rpy="0 0 0" xyz="0 0 0" />
    <dynamics damping="0.0" friction="0.0" />
  </joint>
  <link name="j2s7s300_link_1">
    <inertial>
      <mass value="0.7477" />
      <origin xyz="0 -0.002 -0.0605" />
      <inertia ixx="0.0015203172520400004" ixy="0" ixz="0" iyy="0.0015203172520400004" iyz="0" izz="0.00059816" />
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0" />
      <geometry>
        <sphere radius="0.04" />
      </geometry>
    </collision>
    <collision>
      <origin xyz="0 0.0008 -0.059375" rpy="0 3.12812 1.5708" />
      <geometry>
        <cylinder radius="0.04" length="0.118761" />
      </geometry>
    </collision>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0" />
      <geometry>
        <sphere radius="0.04" />
      </geometry>
      <material name="taskqp_grey" />
    </visual>
    <visual>
      <origin xyz="0 0.0008 -0.059375" rpy="0 3.12812 1.5708" />
      <geometry>
        <cylinder radius="0.04" length="0.118761" />
      </geometry>
      <material name="taskqp_grey" />
    </visual>
  </link>
  <joint name="j2s7s300_joint_1" type="continuous">
    <parent link="j2s7s300_link_base" />
    <child link="j2s7s300_link_1" />
    <axis xyz="0 0 1" />
    <limit effort="40" velocity="0.6283185307179586" />
    <origin rpy="0 3.141592653589793 0" xyz="0 0 0.15675" />
    <dynamics damping="0.0" friction="0.0" />
  </joint>
  <link name="j2s7s300_link_2">
    <inertial>
      <mass value="0.8447" />
      <origin xyz="0 -0.103563213 0" />
      <inertia ixx="0.00247073761701" ixy="0" ixz="0" iyy="0.000380115" iyz="0" izz="0.00247073761701" />
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0" />
      <geometry>
        <sphere radius="0.04" />
      </geometry>
    </collision>
    <collision>
      <origin xyz="0 -0.1025 0" rpy="0 1.5708 -1.5708" />
      <geometry>
        <cylinder radius="0.04" length="0.205" />
      </geometry>
    </collision>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0" />
      <geometry>
        <sphere radius="0.04" />
      </geometry>
      <material name="taskqp_grey" />
    </visual>
    <visual>
      <origin xyz="0 -0.1025 0" rpy="0 1.5708 -1.5708" />
      <geometry>
        <cylinder radius="0.04" length="0.205" />
      </geometry>
      <material name="taskqp_grey" />
    </visual>
  </link>
  <joint name="j2s7s300_joint_2" type="revolute">
    <parent link="j2s7s300_link_1" />
    <child link="j2s7s300_link_2" />
    <axis xyz="0 0 1" />
    <limit effort="80" lower="0.8203047484373349" upper="5.462880558742252" velocity="0.6283185307179586" />
    <origin rpy="-1.5707963267948966 0 3.141592653589793" xyz="0 0.0016 -0.11875" />
    <dynamics damping="0.0" friction="0.0" />
  </joint>
  <link name="j2s7s300_link_3">
    <inertial>
      <mass value="0.8447" />
      <origin xyz="0 0 -0.1022447445" />
      <inertia ixx="0.00247073761701" ixy="0" ixz="0" iyy="0.00247073761701" iyz="0" izz="0.000380115" />
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0" />
      <geometry>
        <sphere radius="0.04" />
      </geometry>
    </collision>
    <collision>
      <origin xyz="0 0 -0.1025" rpy="0 3.14159 0" />
      <geometry>
        <cylinder radius="0.04" length="0.205" />
      </geometry>
    </collision>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0" />
      <geometry>
        <sphere radius="0.04" />
      </geometry>
      <material name="taskqp_grey" />
    </visual>
    <visual>
      <origin xyz="0 0 -0.1025" rpy="0 3.14159 0" />
      <geometry>
        <cylinder radius="0.04" length="0.205" />
      </geometry>
      <material name="taskqp_grey" />
    </visual>
  </link>
  <joint name="j2s7s300_joint_3" type="continuous">
    <parent link="j2s7s300_link_2" />
    <child link="j2s7s300_link_3" />
    <axis xyz="0 0 1" />
    <limit effort="40" velocity="0.6283185307179586" />
    <origin rpy="-1.5707963267948966 0 0" xyz="0 -0.205 0" />
    <dynamics damping="0.0" friction="0.0" />
  </joint>
  <link name="j2s7s300_link_4">
    <inertial>
      <mass value="0.6763" />
      <origin xyz="0 0.081 -0.0086" />
      <inertia ixx="0.0014202243190800001" ixy="0" ixz="0" iyy="0.000304335" iyz="0" izz="0.0014202243190800001" />
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0" />
      <geometry>
        <sphere radius="0.04" />
      </geometry>
    </collision>
    <collision>
      <origin xyz="0 0.10365 -0.0057" rpy="0 1.62573 1.5708" />
      <geometry>
        <cylinder radius="0.04" length="0.207613" />
      </geometry>
    </collision>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0" />
      <geometry>
        <sphere radius="0.04" />
      </geometry>
      <material name="taskqp_grey" />
    </visual>
    <visual>
      <origin xyz="0 0.10365 -0.0057" rpy="0 1.62573 1.5708" />
      <geometry>
        <cylinder radius="0.04" length="0.207613" />
      </geometry>
      <material name="taskqp_grey" />
    </visual>
  </link>
  <joint name="j2s7s300_joint_4" type="revolute">
    <parent link="j2s7s300_link_3" />
    <child link="j2s7s300_link_4" />
    <axis xyz="0 0 1" />
    <limit effort="40" lower="0.5235987755982988" upper="5.759586531581287" velocity="0.6283185307179586" />
    <origin rpy="1.5707963267948966 0 3.141592653589793" xyz="0 0 -0.205" />
    <dynamics damping="0.0" friction="0.0" />
  </joint>
  <link name="j2s7s300_link_5">
    <inertial>
      <mass value="0.463" />
      <origin xyz="0 0.0028848942 -0.0541932613" />
      <inertia ixx="0.0004321316048000001" ixy="0" ixz="0" iyy="0.0004321316048000001" iyz="0" izz="9.260000000000001e-05" />
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0" />
      <geometry>
        <sphere radius="0.04" />
      </geometry>
    </collision>
    <collision>
      <origin xyz="0 0 -0.051875" rpy="0 3.14159 0" />
      <geometry>
        <cylinder radius="0.04" length="0.10375" />
      </geometry>
    </collision>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0" />
      <geometry>
        <sphere radius="0.04" />
      </geometry>
      <material name="taskqp_grey" />
    </visual>
    <visual>
      <origin xyz="0 0 -0.051875" rpy="0 3.14159 0" />
      <geometry>
        <cylinder radius="0.04" length="0.10375" />
      </geometry>
      <material name="taskqp_grey" />
    </visual>
  </link>
  <joint name="j2s7s300_joint_5" type="continuous">
    <parent link="j2s7s300_link_4" />
    <child link="j2s7s300_link_5" />
    <axis xyz="0 0 1" />
    <limit effort="20" velocity="0.8377580409572781" />
    <origin rpy="-1.5707963267948966 0 3.141592653589793" xyz="0 0.2073 -0.0114" />
    <dynamics damping="0.0" friction="0.0" />
  </joint>
  <link name="j2s7s300_link_6">
    <inertial>
      <mass value="0.463" />
      <origin xyz="0 0.0497208855 -0.0028562765" />
      <inertia ixx="0.0004321316048000001" ixy="0" ixz="0" iyy="9.260000000000001e-05" iyz="0" izz="0.0004321316048000001" />
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0" />
      <geometry>
        <sphere radius="0.04" />
      </geometry>
    </collision>
    <collision>
      <origin xyz="0 0.051875 0" rpy="0 1.5708 1.5708" />
      <geometry>
        <cylinder radius="0.04" length="0.10375" />
      </geometry>
    </collision>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0" />
      <geometry>
        <sphere radius="0.04" />
      </geometry>
      <material name="taskqp_grey" />
    </visual>
    <visual>
      <origin xyz="0 0.051875 0" rpy="0 1.5708 1.5708" />
      <geometry>
        <cylinder radius="0.04" length="0.10375" />
      </geometry>
      <material name="taskqp_grey" />
    </visual>
  </link>
  <joint name="j2s7s300_joint_6" type="revolute">
    <parent link="j2s7s300_link_5" />
    <child link="j2s7s300_link_6" />
    <axis xyz="0 0 1" />
    <limit effort="20" lower="1.1344640137963142" upper="5.148721293383272" velocity="0.8377580409572781" />
    <origin rpy="1.5707963267948966 0 3.141592653589793" xyz="0 0 -0.10375" />
    <dynamics damping="0.0" friction="0.0" />
  </joint>
  <link name="j2s7s300_link_7">
    <inertial>
      <mass value="0.99" />
      <origin xyz="0 0 -0.06" />
      <inertia ixx="0.00034532361869999995" ixy="0" ixz="0" iyy="0.00034532361869999995" iyz="0" izz="0.0005815999999999999" />
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0" />
      <geometry>
        <sphere radius="0.04" />
      </geometry>
    </collision>
    <collision>
      <origin xyz="0 0 -0.08" rpy="0 3.14159 0" />
      <geometry>
        <cylinder radius="0.04" length="0.16" />
      </geometry>
    </collision>
    <collision>
      <origin xyz="0.001395 0.01563 -0.057335" rpy="0 2.87444 1.48178" />
      <geometry>
        <cylinder radius="0.04" length="0.118887" />
      </geometry>
    </collision>
    <collision>
      <origin xyz="0.01113 -0.013535 -0.05741" rpy="0 2.84534 -0.882597" />
      <geometry>
        <cylinder radius="0.04" length="0.12005" />
      </geometry>
    </collision>
    <collision>
      <origin xyz="-0.01113 -0.013535 -0.05741" rpy="0 2.84534 -2.259" />
      <geometry>
        <cylinder radius="0.04" length="0.12005" />
      </geometry>
    </collision>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0" />
      <geometry>
        <sphere radius="0.04" />
      </geometry>
      <material name="taskqp_grey" />
    </visual>
    <visual>
      <origin xyz="0 0 -0.08" rpy="0 3.14159 0" />
      <geometry>
        <cylinder radius="0.04" length="0.16" />
      </geometry>
      <material name="taskqp_grey" />
    </visual>
    <visual>
      <origin xyz="0.001395 0.01563 -0.057335" rpy="0 2.87444 1.48178" />
      <geometry>
        <cylinder radius="0.04" length="0.118887" />
      </geometry>
      <material name="taskqp_grey" />
    </visual>
    <visual>
      <origin xyz="0.01113 -0.013535 -0.05741" rpy="0 2.84534 -0.882597" />
      <geometry>
        <cylinder radius="0.04" length="0.12005" />
      </geometry>
      <material name="taskqp_grey" />
    </visual>
    <visual>
      <origin xyz="-0.01113 -0.013535 -0.05741" rpy="0 2.84534 -2.259" />
      <geometry>
        <cylinder radius="0.04" length="0.12005" />
      </geometry>
      <material name="taskqp_grey" />
    </visual>
  </link>
  <joint name="j2s7s300_joint_7" type="continuous">
    <parent link="j2s7s300_link_6" />
    <child link="j2s7s300_link_7" />
    <axis xyz="0 0 1" />
    <limit effort="20" velocity="0.8377580409572781" />
    <origin rpy="-1.5707963267948966 0 3.141592653589793" xyz="0 0.10375 0" />
    <dynamics damping="0.0" friction="0.0" />
  </joint>
  <link name="j2s7s300_end_effector" />
  <joint name="j2s7s300_joint_end_effector" type="fixed">
    <parent link="j2s7s300_link_7" />
    <child link="j2s7s300_end_effector" />
    <axis xyz="0 0 0" />
    <origin rpy="3.141592653589793 0 1.5707963267948966" xyz="0 0 -0.1600" />
  </joint>
  <link name="j2s7s300_link_finger_1">
    <inertial>
      <mass value="0.01" />
      <origin xyz="0.022 0 0" />
      <inertia ixx="7.8999684e-07" ixy="0" ixz="0" iyy="7.8999684e-07" iyz="0" izz="8e-08" />
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0" />
      <geometry>
        <sphere radius="0.012" />
      </geometry>
    </collision>
    <collision>
      <origin xyz="0.022 -0.0015 0" rpy="0 1.5708 -0.0680765" />
      <geometry>
        <cylinder radius="0.012" length="0.0441022" />
      </geometry>
    </collision>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0" />
      <geometry>
        <sphere radius="0.012" />
      </geometry>
      <material name="taskqp_grey" />
    </visual>
    <visual>
      <origin xyz="0.022 -0.0015 0" rpy="0 1.5708 -0.0680765" />
      <geometry>
        <cylinder radius="0.012" length="0.0441022" />
      </geometry>
      <material name="taskqp_grey" />
    </visual>
  </link>
  <joint name="j2s7s300_joint_finger_1" type="revolute">
    <parent link="j2s7s300_link_7" />
    <child link="j2s7s300_link_finger_1" />
    <axis xyz="0 0 1" />
    <origin rpy="-1.7047873384941834 0.6476144647144773 1.67317415161155" xyz="0.00279 0.03126 -0.11467" />
    <limit effort="2" lower="0" upper="1.51" velocity="1" />
  </joint>
  <link name="j2s7s300_link_finger_tip_1">
    <inertial>
      <mass value="0.01" />
      <origin xyz="0.022 0 0" />
      <inertia ixx="7.8999684e-07" ixy="0" ixz="0" iyy="7.8999684e-07" iyz="0" izz="8e-08" />
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0" />
      <geometry>
        <sphere radius="0.012" />
      </geometry>
    </collision>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0" />
      <geometry>
        <sphere radius="0.012" />
      </geometry>
      <material name="taskqp_grey" />
    </visual>
  </link>
  <joint name="j2s7s300_joint_finger_tip_1" type="revolute">
    <parent link="j2s7s300_link_finger_1" />
    <child link="j2s7s300_link_finger_tip_1" />
    <axis xyz="0 0 1" />
    <origin rpy="0 0 0" xyz="0.044 -0.003 0" />
    <limit effort="2" lower="0" upper="2" velocity="1" />
  </joint>
  <link name="j2s7s300_link_finger_2">
    <inertial>
      <mass value="0.01" />
      <origin xyz="0.022 0 0" />
      <inertia ixx="7.8999684e-07" ixy="0" ixz="0" iyy="7.8999684e-07" iyz="0" izz="8e-08" />
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0" />
      <geometry>
        <sphere radius="0.012" />
      </geometry>
    </collision>
    <collision>
      <origin xyz="0.022 -0.0015 0" rpy="0 1.5708 -0.0680765" />
      <geometry>
        <cylinder radius="0.012" length="0.0441022" />
      </geometry>
    </collision>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0" />
      <geometry>
        <sphere radius="0.012" />
      </geometry>
      <material name="taskqp_grey" />
    </visual>
    <visual>
      <origin xyz="0.022 -0.0015 0" rpy="0 1.5708 -0.0680765" />
      <geometry>
        <cylinder radius="0.012" length="0.0441022" />
      </geometry>
      <material name="taskqp_grey" />
    </visual>
  </link>
  <joint name="j2s7s300_joint_finger_2" type="revolute">
    <parent link="j2s7s300_link_7" />
    <child link="j2s7s300_link_finger_2" />
    <axis xyz="0 0 1" />
    <origin rpy="-1.570796327 .649262481663582 -1.38614049188413" xyz="0.02226 -0.02707 -0.11482" />
    <limit effort="2" lower="0" upper="1.51" velocity="1" />
  </joint>
  <link name="j2s7s300_link_finger_tip_2">
    <inertial>
      <mass value="0.01" />
      <origin xyz="0.022 0 0" />
      <inertia ixx="7.8999684e-07" ixy="0" ixz="0" iyy="7.8999684e-07" iyz="0" izz="8e-08" />
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0" />
      <geometry>
        <sphere radius="0.012" />
      </geometry>
    </collision>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0" />
      <geometry>
        <sphere radius="0.012" />
      </geometry>
      <material name="taskqp_grey" />
    </visual>
  </link>
  <joint name="j2s7s300_joint_finger_tip_2" type="revolute">
    <parent link="j2s7s300_link_finger_2" />
    <child link="j2s7s300_link_finger_tip_2" />
    <axis xyz="0 0 1" />
    <origin rpy="0 0 0" xyz="0.044 -0.003 0" />
    <limit effort="2" lower="0" upper="2" velocity="1" />
  </joint>
  <link name="j2s7s300_link_finger_3">
    <inertial>
      <mass value="0.01" />
      <origin xyz="0.022 0 0" />
      <inertia ixx="7.8999684e-07" ixy="0" ixz="0" iyy="7.8999684e-07" iyz="0" izz="8e-08" />
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0" />
      <geometry>
        <sphere radius="0.012" />
      </geometry>
    </collision>
    <collision>
      <origin xyz="0.022 -0.0015 0" rpy="0 1.5708 -0.0680765" />
      <geometry>
        <cylinder radius="0.012" length="0.0441022" />
      </geometry>
    </collision>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0" />
      <geometry>
        <sphere radius="0.012" />
      </geometry>
      <material name="taskqp_grey" />
    </visual>
    <visual>
      <origin xyz="0.022 -0.0015 0" rpy="0 1.5708 -0.0680765" />
      <geometry>
        <cylinder radius="0.012" length="0.0441022" />
      </geometry>
      <material name="taskqp_grey" />
    </visual>
  </link>
  <joint name="j2s7s300_joint_finger_3" type="revolute">
    <parent link="j2s7s300_link_7" />
    <child link="j2s7s300_link_finger_3" />
    <axis xyz="0 0 1" />
    <origin rpy="-1.570796327 .649262481663582 -1.75545216211587" xyz="-0.02226 -0.02707 -0.11482" />
    <limit effort="2" lower="0" upper="1.51" velocity="1" />
  </joint>
  <link name="j2s7s300_link_finger_tip_3">
    <inertial>
      <mass value="0.01" />
      <origin xyz="0.022 0 0" />
      <inertia ixx="7.8999684e-07" ixy="0" ixz="0" iyy="7.8999684e-07" iyz="0" izz="8e-08" />
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0" />
      <geometry>
        <sphere radius="0.012" />
      </geometry>
    </collision>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0" />
      <geometry>
        <sphere radius="0.012" />
      </geometry>
      <material name="taskqp_grey" />
    </visual>
  </link>
  <joint name="j2s7s300_joint_finger_tip_3" type="revolute">
    <parent link="j2s7s300_link_finger_3" />
    <child link="j2s7s300_link_finger_tip_3" />
    <axis xyz="0 0 1" />
    <origin rpy="0 0 0" xyz="0.044 -0.003 0" />
    <limit effort="2" lower="0" upper="2" velocity="1" />
  </joint>
</robot>
