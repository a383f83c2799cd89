    <joint name="$name" value="$value"/>
