# A robot's odometry scales as its localizer has learnt them against the sonar (true motion per
# motion the odometry counted; 1: the odometry is right) and their std-devs. The localizer
# publishes it latched on ROBOT/odometry_scales; the Controller runs each move in them.
Header header
float64 rotation
float64 rotation_sd
float64 translation
float64 translation_sd
