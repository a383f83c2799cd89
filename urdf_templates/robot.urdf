<?xml version="1.0" encoding="utf-8"?>
<!-- $comment -->
<robot name="$name">
$materials
$links
$joints
</robot>
