# A big box began to move under two (or more) robots: who pushed it and when each robot's
# advance command reached it (the simulator's clock, s). start_skew is the largest difference
# between those times: how far apart the robots began to push.
Header header
string box
string[] robots
float64[] command_times
float64 start_skew
