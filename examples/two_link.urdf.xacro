<?xml version="1.0"?>
<robot name="two_link" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:arg name="prefix" default=""/>
  <xacro:property name="L" value="0.5"/>
  <xacro:macro name="rod" params="name parent x">
    <link name="$(arg prefix)${name}">
      <inertial>
        <origin xyz="${L / 2} 0 0"/>
        <mass value="2"/>
        <inertia ixx="1e-6" iyy="${2 * L**2 / 12}" izz="${2 * L**2 / 12}" ixy="0" ixz="0" iyz="0"/>
      </inertial>
    </link>
    <joint name="$(arg prefix)${name}_joint" type="revolute">
      <parent link="$(arg prefix)${parent}"/>
      <child link="$(arg prefix)${name}"/>
      <origin xyz="${x} 0 0"/>
      <axis xyz="0 0 1"/>
      <limit lower="${-pi}" upper="${pi}" effort="10" velocity="2"/>
    </joint>
  </xacro:macro>
  <link name="$(arg prefix)base"/>
  <xacro:rod name="upper" parent="base" x="0"/>
  <xacro:rod name="fore" parent="upper" x="${L}"/>
  <link name="$(arg prefix)tool"/>
  <joint name="$(arg prefix)tool_joint" type="fixed">
    <parent link="$(arg prefix)fore"/>
    <child link="$(arg prefix)tool"/>
    <origin xyz="${L} 0 0"/>
  </joint>
</robot>
