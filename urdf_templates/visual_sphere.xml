    <visual name="$name">
      <origin xyz="$xyz" rpy="$rpy"/>
      <geometry>
        <sphere radius="$radius"/>
      </geometry>
      <material name="$material"/>
    </visual>
