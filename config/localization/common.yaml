# Settings shared by every hmcl-localize configuration; the variants include this file, add their
# sensors and observation terms and override what differs. Every key: docs/localization.md.
filter:
  num_particles: 500            # J while tracking
  global_num_particles: 20000   # J for --global (reduced to num_particles once converged)
  # --global starts with max(global_num_particles, this × the standable floor area): the search
  # needs particles near the true pose (xy and yaw) at the start, however large the map
  # (docs/localization.md, "Particles per m²"); 600 ≈ 43000 on the 72 m² sim office.
  global_particles_per_m2: 600
  threads: 2
  seed: 1
  update:                       # when a measurement runs an update (any trigger suffices)
    min_distance: 0.05          # [m] walked since the last update
    min_rotation: 0.1           # [rad] turned since the last update
    max_interval: 2.0           # [s] since the last update
    every_n: 0                  # every n-th measurement; 0: off
  resample:                     # when and how to resample
    when: n_eff                 # n_eff | every_n | always
    n_eff_threshold: 0.5        # resample when N_eff < 0.5 J
    scheme: low_variance        # or multinomial
    kld:                        # adaptive particle count (KLD-sampling, Fox 2003)
      enabled: false
  max_odometry_jump: 0.5        # [m] per update; larger increments are reported
  converged_xy_stddev: 0.15     # [m] global -> tracking
  global_cell_spacing: 0.1      # [m]
  global_tempering: 0.1         # log-likelihoods × this while GLOBAL: hypotheses survive ambiguous first views
  map_sigma: -1                 # [m] the map's own error, added to the reported x/y(/z) variance; -1: resolution / √24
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
  learn_drift:                  # learn the odometry's systematic drift while tracking (docs/localization.md)
    enabled: true
    prior_m: 0.5                # [m] the prior "no drift" weighs as much as this much walking
    window_m: 20.0              # [m] older motion is forgotten over about this distance
    max_correction: 0.25        # at most this far from the identity, per entry
    yaw_radius: 0.3             # [m/rad] a radian turned counts as this many metres
    settle_s: 1.0               # [s] a step is learned only after tracking this long past it, map not in doubt
