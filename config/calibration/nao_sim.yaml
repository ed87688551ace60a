# hmcl-calibrate output: include it from a localization config (it sets only motion:).
# Fitted on:
#   session_1_odo.lcmlog
#   session_2_odo.lcmlog
# 598 increments, distance segmentation (0.05 m / 0.1 rad: noise is per update of that size); full form, cauchy loss.
# Drift matrix M: calibrated planar increment u'' = M u', u' = (dx, dy, dyaw) of the odometry
# increment in the torso frame; noise sigma = A |u''| per update (localization motion model).
# Standard deviations of M (ceres::Covariance): [[0.00251345, 0.00363219, 0.00142248], [0.00235866, 0.00340854, 0.00137167], [0.00402894, 0.00592219, 0.00329372]]
motion:
  drift_matrix: [[0.915952, -0.000680411, 0.000226272], [0.0228108, 0.966594, 1.44978e-05], [0.0439079, 0.0128726, 0.954421]]
  noise_matrix: [[0.0322902, 0.0368044, 0.00762052], [0.0302233, 0.0335605, 0.0075867], [0.0511298, 0.0578999, 0.0254573]]
  z_noise_per_m: 0.0394463
  roll_noise_per_m: 0.0985764
  pitch_noise_per_m: 0.112789
