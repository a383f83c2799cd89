    <visual name="$name">
      <origin xyz="$xyz" rpy="$rpy"/>
      <geometry>
        <cylinder radius="$radius" length="$length"/>
      </geometry>
      <material name="$material"/>
    </visual>
