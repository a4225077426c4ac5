# Mirrors p2os_msgs/SonarArray (same MD5). ranges[i] is sonar i's range in metres.
Header header
int32 ranges_count
float64[] ranges
