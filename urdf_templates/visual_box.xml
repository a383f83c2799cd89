    <visual name="$name">
      <origin xyz="$xyz" rpy="$rpy"/>
      <geometry>
        <box size="$size"/>
      </geometry>
      <material name="$material"/>
    </visual>
