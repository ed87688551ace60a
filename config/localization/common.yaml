# Settings shared by every hmcl-localize configuration; the variants include this file and
# override what differs. Every key is documented in docs/localization.md.
filter:
  num_particles: 500            # J while tracking
  global_num_particles: 20000   # J for --global (reduced to num_particles once converged)
  resample_threshold: 0.5       # resample when N_eff < 0.5 J
  resampling: low_variance      # or multinomial
  update_min_distance: 0.05     # [m] walked before the next update
  update_min_rotation: 0.1      # [rad] turned before the next update
  update_max_interval: 2.0      # [s] at the latest
  threads: 2
  seed: 1
  use_height: true
  use_attitude: true
  max_odometry_jump: 0.5        # [m] per update; larger increments are reported
  converged_xy_stddev: 0.15     # [m] global -> tracking
  global_cell_spacing: 0.1      # [m]
  recovery: true                # kidnapped-robot recovery (augmented MCL)
  recovery_alpha_slow: 0.01
  recovery_alpha_fast: 0.3
  recovery_max_fraction: 0.25
  min_log_likelihood_per_beam: -20.0

# Uncalibrated motion model (identity drift matrix); hmcl-calibrate writes a file with this
# section that a configuration includes instead.
motion:
  drift_matrix: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]
  noise_matrix: [[0.15, 0.02, 0.02], [0.05, 0.1, 0.02], [0.1, 0.05, 0.2]]
  z_noise_per_m: 0.05
  roll_noise_per_m: 0.05
  pitch_noise_per_m: 0.05

height:
  sigma: 0.02

attitude:
  sigma_roll: 0.01
  sigma_pitch: 0.01
