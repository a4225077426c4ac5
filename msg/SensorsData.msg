# Everything one robot's Controller reports to PELEA, gathered by the Sensors node
# (thesis annex D.1.2, myjava_msgs/SensorsData).
SonarArray sonar
MotorState motor
BatteryState battery
nav_msgs/Odometry odometry
