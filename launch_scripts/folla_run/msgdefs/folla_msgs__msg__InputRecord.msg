builtin_interfaces/Time received
bool has_time
uint64 seq
string input
string type
uint64 call_id
uint8[] data
================================================================================
MSG: builtin_interfaces/Time
int32 sec
uint32 nanosec
