  <link name="$name">
$visuals$inertial  </link>
