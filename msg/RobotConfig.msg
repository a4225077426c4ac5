# A robot's own motion limits and timings, from its ARCOS CONFIG packet (CONFIGpac), in
# REP 103 units. The driver asks for it on every connection and publishes it latched on
# ROBOT/robot_config. *_top: the firmware's ceilings; the others: what the robot uses now.
Header header
string name
string robot_class
string subclass
string firmware
float64 trans_vel_top      # m/s
float64 trans_accel_top    # m/s^2
float64 rot_vel_top        # rad/s
float64 rot_accel_top      # rad/s^2
float64 trans_vel_max      # m/s
float64 trans_accel        # m/s^2
float64 trans_decel        # m/s^2
float64 rot_vel_max        # rad/s
float64 rot_accel          # rad/s^2
float64 rot_decel          # rad/s^2
float64 sip_cycle          # s
float64 watchdog           # s
