# Euler angles with their 3x3 covariance.
std_msgs/Header header
geometry_msgs/Vector3 angles  # angles in the order of axes (x = first, y = second, z = third)
string axes                   # axis sequence, e.g. "sxyz" (s = static/extrinsic, r = rotating/intrinsic)
bool degrees                  # true: angles in degrees, false: radians
float64[9] covariance         # row-major, in the units of the angles squared
