<?xml version="1.0"?>
<!-- The preset bluerov2-heavy-alpha written as a ROS URDF (forward-left-up, z up; REP 103), made by
     tests/models/ros_urdf.py: the test data of `uvms model import`. Not a source of numbers. -->
<robot name="bluerov2-heavy-alpha-ros">
  <link name="vehicle">
    <inertial>
      <origin xyz="0.003153529369 0.0 -0.003244686078" rpy="0 0 0"/>
      <mass value="13.841"/>
      <inertia ixx="0.2658370896" iyy="0.2418916634" izz="0.3761227738" ixy="0.0" ixz="0.005606817542" iyz="0.0"/>
    </inertial>
  </link>
  <link name="m2_1_1_link">
    <inertial>
      <origin xyz="0.0 0.0 0.0165" rpy="0 0 0"/>
      <mass value="0.194"/>
      <inertia ixx="3.70055e-05" iyy="3.70055e-05" izz="3.88e-05" ixy="0.0" ixz="0.0" iyz="0.0"/>
    </inertial>
  </link>
  <joint name="m2_1_1_link_joint" type="continuous">
    <parent link="vehicle"/>
    <child link="m2_1_1_link"/>
    <origin xyz="0.203 0.0 -0.1457" rpy="3.141592653589793 0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit effort="9.0" velocity="0.5"/>
  </joint>
  <link name="m2_joint_link">
    <inertial>
      <origin xyz="-0.02 0.0 -0.07255333333" rpy="0 0 0"/>
      <mass value="0.429"/>
      <inertia ixx="0.001352706994" iyy="0.001408635883" izz="0.0001518977778" ixy="0.0" ixz="-0.0002216309333" iyz="0.0"/>
    </inertial>
  </link>
  <joint name="m2_joint_link_joint" type="continuous">
    <parent link="m2_1_1_link"/>
    <child link="m2_joint_link"/>
    <origin xyz="-0.02 0.0 0.033" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit effort="9.0" velocity="0.5"/>
  </joint>
  <link name="m2_1_2_link">
    <inertial>
      <origin xyz="0.02 0.0 0.0165" rpy="0 0 0"/>
      <mass value="0.115"/>
      <inertia ixx="2.193625e-05" iyy="2.193625e-05" izz="2.3e-05" ixy="0.0" ixz="0.0" iyz="0.0"/>
    </inertial>
  </link>
  <joint name="m2_1_2_link_joint" type="continuous">
    <parent link="m2_joint_link"/>
    <child link="m2_1_2_link"/>
    <origin xyz="-0.04 0.0 -0.1453" rpy="0.0 0.0 3.14159"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit effort="9.0" velocity="0.5"/>
  </joint>
  <link name="m1_link">
    <inertial>
      <origin xyz="0.0 0.0 0.08017435622" rpy="0 0 0"/>
      <mass value="0.466"/>
      <inertia ixx="0.001247573934" iyy="0.001234456434" izz="8.69575e-05" ixy="0.0" ixz="0.0" iyz="0.0"/>
    </inertial>
  </link>
  <joint name="m1_link_joint" type="continuous">
    <parent link="m2_1_2_link"/>
    <child link="m1_link"/>
    <origin xyz="0.02 0.0 0.033" rpy="0.0 0.0 2.09439"/>
    <axis xyz="0.0 0.0 -1.0"/>
    <limit effort="9.0" velocity="0.5"/>
  </joint>
  <link name="end_effector"/>
  <joint name="end_effector_mount" type="fixed">
    <parent link="m1_link"/>
    <child link="end_effector"/>
    <origin xyz="0.0 0.0 0.19665" rpy="0.0 0.0 0.0"/>
  </joint>
</robot>
