  <joint name="$name" type="fixed">
    <parent link="$parent"/>
    <child link="$child"/>
    <origin xyz="$xyz" rpy="$rpy"/>
  </joint>
