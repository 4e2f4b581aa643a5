<?xml version="1.0"?>
<!-- A two-joint arm with a mesh link found through package://, for loader tests. -->
<robot name="two_link">
  <link name="base"><inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><geometry><box size="0.1 0.1 0.1"/></geometry></visual></link>
  <link name="upper"><inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><geometry><mesh filename="package://fixture_robot/meshes/cube.obj" scale="2 2 2"/></geometry></visual>
    <collision><geometry><mesh filename="meshes/cube.obj"/></geometry></collision></link>
  <link name="tip"/>
  <link name="side"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="upper"/><origin xyz="0 0 0.1"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" velocity="1" effort="10"/></joint>
  <joint name="j2" type="revolute"><parent link="upper"/><child link="tip"/><origin xyz="0 0 0.3"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" velocity="1" effort="10"/></joint>
  <joint name="js" type="revolute"><parent link="base"/><child link="side"/><origin xyz="0.1 0 0"/><axis xyz="1 0 0"/><limit lower="-1" upper="1" velocity="1" effort="10"/></joint>
</robot>
