# One robot or box of the simulator's ground truth.
string name                       # PDDL name: player-01, stone-01, big-01
string kind                       # "robot", "stone" or "big"
geometry_msgs/Pose2D pose         # true pose in the map frame (m, rad)
geometry_msgs/Pose2D odometry     # robots: the robot's own odometry (its odom frame)
int32[] columns                   # the cell(s) it covers: pos-COLUMN-ROW
int32[] rows
