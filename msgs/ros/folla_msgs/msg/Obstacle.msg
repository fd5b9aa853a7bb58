# Obstacle.msg — one tracked obstacle (a pedestrian's virtual box)
uint32 id                        # track id, stable while the track lives
geometry_msgs/Point position     # centre of the circle enclosing the cluster
geometry_msgs/Vector3 velocity   # estimated velocity, m/s
float64 radius                   # radius of that circle, m (not enlarged by the wheelchair)
