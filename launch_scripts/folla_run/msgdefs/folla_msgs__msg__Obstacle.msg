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
