# Mirrors p2os_msgs/MotorState (same MD5): 1 = motors enabled, 0 = disabled.
int32 state
