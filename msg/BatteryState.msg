# Mirrors p2os_msgs/BatteryState (same MD5). Battery voltage in volts.
Header header
float32 voltage
