  <material name="$name">
    <color rgba="$rgba"/>
  </material>
