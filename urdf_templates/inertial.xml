    <inertial>
      <origin xyz="$xyz" rpy="0 0 0"/>
      <mass value="$mass"/>
      <inertia ixx="$ixx" ixy="$ixy" ixz="$ixz" iyy="$iyy" iyz="$iyz" izz="$izz"/>
    </inertial>
