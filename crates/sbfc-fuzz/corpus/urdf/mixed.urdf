<?xml version="1.0"?>
<!-- A synthetic chain for sbfc's tests, covering what the UR5 and Panda fixtures do not:
     prismatic and continuous joints, axes off the coordinate axes and reversed, fixed joints
     with rotated origins, inertial frames with rpy, a fixed side branch with mass, a massless
     link, and a joint (wrist_lock) meant to be locked at 0.6 rad. Axes are unit vectors (URDF
     asks for it; Pinocchio does not normalise them). -->
<robot name="mixed">
  <link name="world"/>
  <joint name="mount" type="fixed">
    <parent link="world"/><child link="base"/>
    <origin xyz="0.1 -0.2 0.3" rpy="0.2 -0.1 0.4"/>
  </joint>
  <link name="base">
    <inertial><mass value="7"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>
  </link>
  <joint name="slide" type="prismatic">
    <parent link="base"/><child link="carriage"/>
    <origin xyz="0 0 0.2" rpy="0 0.3 0"/>
    <axis xyz="0.6666666666666666 0.6666666666666666 0.3333333333333333"/>
    <limit lower="-0.5" upper="0.5" effort="200" velocity="1"/>
  </joint>
  <link name="carriage">
    <inertial>
      <origin xyz="0.05 0.02 -0.03" rpy="0.3 0.2 0.1"/>
      <mass value="3.5"/>
      <inertia ixx="0.05" ixy="0.001" ixz="-0.002" iyy="0.04" iyz="0.003" izz="0.06"/>
    </inertial>
  </link>
  <joint name="spin" type="continuous">
    <parent link="carriage"/><child link="rotor"/>
    <origin xyz="0.1 0 0.05" rpy="-0.5 0 1.2"/>
    <axis xyz="0 0 -1"/>
    <limit effort="50" velocity="6"/>
  </joint>
  <link name="rotor">
    <inertial>
      <origin xyz="0.2 0.01 0" rpy="0 0 0"/>
      <mass value="2"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.03"/>
    </inertial>
  </link>
  <joint name="sensor_mount" type="fixed">
    <parent link="rotor"/><child link="sensor"/>
    <origin xyz="0 0.1 0.1" rpy="1 0 0"/>
  </joint>
  <link name="sensor">
    <inertial>
      <origin xyz="0.01 0 0.02"/>
      <mass value="0.4"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.002"/>
    </inertial>
  </link>
  <joint name="bracket" type="fixed">
    <parent link="rotor"/><child link="bracket_link"/>
    <origin xyz="0.4 0 0" rpy="0 1.5707963267948966 0"/>
  </joint>
  <link name="bracket_link"/>
  <joint name="elbow" type="revolute">
    <parent link="bracket_link"/><child link="forearm"/>
    <origin xyz="0 0.05 0" rpy="0.1 0.2 0.3"/>
    <axis xyz="0.36 -0.48 0.8"/>
    <limit lower="-2" upper="2" effort="30" velocity="3"/>
  </joint>
  <link name="forearm">
    <inertial>
      <origin xyz="0.15 0 0.02" rpy="0.4 -0.3 0.2"/>
      <mass value="1.2"/>
      <inertia ixx="0.004" ixy="0.0002" ixz="0" iyy="0.02" iyz="0.0001" izz="0.021"/>
    </inertial>
  </link>
  <joint name="wrist_lock" type="revolute">
    <parent link="forearm"/><child link="wrist"/>
    <origin xyz="0.3 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="10" velocity="3"/>
  </joint>
  <link name="wrist">
    <inertial>
      <origin xyz="0.05 0 0.01"/>
      <mass value="0.5"/>
      <inertia ixx="0.0005" ixy="0" ixz="0" iyy="0.0008" iyz="0" izz="0.0009"/>
    </inertial>
  </link>
  <joint name="tool" type="revolute">
    <parent link="wrist"/><child link="flange"/>
    <origin xyz="0.08 0 0" rpy="0 1.5707963267948966 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="5" velocity="5"/>
  </joint>
  <link name="flange">
    <inertial>
      <origin xyz="0 0.01 0.03"/>
      <mass value="0.3"/>
      <inertia ixx="0.0003" ixy="0" ixz="0" iyy="0.0003" iyz="0" izz="0.0001"/>
    </inertial>
  </link>
</robot>
