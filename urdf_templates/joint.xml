  <joint name="$name" type="$type">
    <parent link="$parent"/>
    <child link="$child"/>
    <origin xyz="$xyz" rpy="$rpy"/>
    <axis xyz="0 0 1"/>
    <limit lower="$lower" upper="$upper" effort="$effort" velocity="$velocity"/>
  </joint>
