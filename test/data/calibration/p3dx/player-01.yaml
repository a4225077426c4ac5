# made by bench/localization.py --profile p3dx --calibrate --rounds 3 (209ec40, after the Sensors node's pose/sonar pairing fix): three rounds of
# experiments 1-3 and three-robots on the p3dx profile, seeds 1001-1012, each from the one before; the simulated slip is 1 %
# odometry calibration of player-01, as its localizer learnt it (p3dx_sokoban localization.OdometryCalibration)
robot: player-01
rotation_scale: 0.988447
rotation_scale_sd: 0.008295
translation_scale: 0.983882
translation_scale_sd: 0.009254
