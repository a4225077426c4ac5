# made by bench/localization.py --profile p3dx --calibrate --rounds 3 --seeds 0 (edb2c76..e3fcf3b): three rounds of
# experiments 1-3 and three-robots on the p3dx profile, seeds 1001-1012, each from the one before; the simulated slip is 1 %
# odometry calibration of player-01, as its localizer learnt it (p3dx_sokoban localization.OdometryCalibration)
robot: player-01
rotation_scale: 0.992827
rotation_scale_sd: 0.008359
translation_scale: 0.987697
translation_scale_sd: 0.009004
