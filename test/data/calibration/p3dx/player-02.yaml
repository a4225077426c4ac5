# made by bench/localization.py --profile p3dx --calibrate (f19ff49): runs of experiments 1-3 and
# three-robots on the p3dx profile, seeds 1001-1004, each from the one before; the simulated slip is 1 %
# odometry calibration of player-02, as its localizer learnt it (p3dx_sokoban localization.OdometryCalibration)
robot: player-02
rotation_scale: 0.99177
rotation_scale_sd: 0.008824
translation_scale: 0.99118
translation_scale_sd: 0.007906
