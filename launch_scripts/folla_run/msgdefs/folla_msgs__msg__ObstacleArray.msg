std_msgs/Header header
folla_msgs/Obstacle[] obstacles
================================================================================
MSG: std_msgs/Header
builtin_interfaces/Time stamp
string frame_id
================================================================================
MSG: builtin_interfaces/Time
int32 sec
uint32 nanosec
================================================================================
MSG: folla_msgs/Obstacle
uint32 id
geometry_msgs/Point position
geometry_msgs/Vector3 velocity
float64 radius
================================================================================
MSG: geometry_msgs/Point
float64 x
float64 y
float64 z
================================================================================
MSG: geometry_msgs/Vector3
float64 x
float64 y
float64 z
