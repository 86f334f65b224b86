# A rotation as a unit axis and an angle about it.
std_msgs/Header header
geometry_msgs/Vector3 axis  # unit axis
float64 angle               # radians in [0, pi], or degrees in [0, 180] where degrees is set
