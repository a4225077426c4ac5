# made by bench/localization.py --profile p3dx --calibrate --rounds 3 --seeds 0 (99160d8, after censored readings that agree with the estimate stopped pulling it): three rounds of
# experiments 1-3 and three-robots on the p3dx profile, seeds 1001-1012, each from the one before; the simulated slip is 1 % (truth 0.99)
# odometry calibration of player-02, as its localizer learnt it (p3dx_sokoban localization.OdometryCalibration)
robot: player-02
rotation_scale: 0.993364
rotation_scale_sd: 0.008131
translation_scale: 0.990816
translation_scale_sd: 0.008385
