# made by bench/localization.py --profile p3dx --calibrate (f19ff49): runs of experiments 1-3 and
# three-robots on the p3dx profile, seeds 1001-1004, each from the one before; the simulated slip is 1 %
# odometry calibration of player-03, as its localizer learnt it (p3dx_sokoban localization.OdometryCalibration)
robot: player-03
rotation_scale: 0.988282
rotation_scale_sd: 0.014806
translation_scale: 0.989662
translation_scale_sd: 0.023595
