# InputRecord.msg — one input of a node's core, as the node received it, for replay.
# A node publishes these on ~/inputs when its parameter record_inputs is true; the
# first record of each run of the node is its parameters.
builtin_interfaces/Time received   # the node clock when the input was handled
bool has_time                       # false before the node clock had a time (no /clock yet)
uint64 seq                          # 0, 1, 2, ... per run of the node: a gap means a lost record
string input                        # what it is: a topic ("/odom"), "tick", "/replan", ...
string type                         # ROS 2 type of data ("nav_msgs/msg/Odometry"), "" when none
uint64 call_id                      # the service call a request or reply belongs to, else 0
uint8[] data                        # the message in CDR (with its encapsulation header)
