<?xml version="1.0"?>
<!-- A small vehicle with a 2-joint arm, a camera fixed to the hull and a tool frame: for the tests. -->
<robot name="small_arm">
  <!-- Written forward-right-down (uvms's convention), not ROS's FLU: say so to from_urdf. -->
  <uvms frame="frd"/>
  <link name="vehicle">
    <inertial>
      <origin xyz="0 0 0.02" rpy="0 0 0"/>
      <mass value="10.0"/>
      <inertia ixx="0.3" iyy="0.25" izz="0.4" ixy="0.01" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <link name="camera">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.001" iyy="0.001" izz="0.001" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <joint name="camera_mount" type="fixed">
    <parent link="vehicle"/>
    <child link="camera"/>
    <origin xyz="0.3 0 -0.1" rpy="0 0 0"/>
  </joint>
  <link name="link1">
    <inertial>
      <origin xyz="0.1 0 0" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.0002" iyy="0.002" izz="0.002" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <joint name="shoulder" type="continuous">
    <parent link="vehicle"/>
    <child link="link1"/>
    <origin xyz="0.2 0.0 0.15" rpy="0 0 0.3"/>
    <axis xyz="0 0 1"/>
    <dynamics damping="0.4"/>
  </joint>
  <link name="link2">
    <inertial>
      <origin xyz="0.05 0 0" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.0001" iyy="0.001" izz="0.001" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <joint name="slide" type="prismatic">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0.2 0 0" rpy="0.5 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="0.1" effort="10" velocity="1"/>
  </joint>
  <link name="tool"/>
  <joint name="tool_mount" type="fixed">
    <parent link="link2"/>
    <child link="tool"/>
    <origin xyz="0.1 0 0" rpy="0 1.5707963267948966 0"/>
  </joint>
</robot>
