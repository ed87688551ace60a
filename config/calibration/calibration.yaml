# hmcl-calibrate settings (every key optional; the values here are the defaults).
#   hmcl-calibrate --config config/calibration/calibration.yaml --log a.lcmlog ... --out calib.yaml
calibration:
  # Robot + odometry config for logs with JOINT_STATE but no ODOMETRY (relative to this file).
  odometry_config: ../robots/nao/odometry.yaml
  segmentation:
    mode: distance          # distance | step (one per support-foot change) | time
    min_distance: 0.05      # [m] as the localization's filter.update.min_distance: the noise is per update
    min_rotation: 0.1       # [rad] as filter.update.min_rotation
    window_s: 0.5           # [s] for mode: time
    max_truth_gap_s: 0.1    # ground truth is interpolated only between samples this close
    max_error_translation: 0.1  # [m] an increment whose truth differs more from the odometry is a jump
    max_error_rotation: 0.3     # [rad]
  fit:
    form: full              # full | planar (no translation <-> yaw terms) | diagonal
    loss: cauchy            # cauchy | huber | none, on residuals in units of their sigma
    loss_scale: 2.0
    excitation_window: 10   # increments per window for the coherent-motion check
    excitation_dead_band: [0.05, 0.05, 0.05]  # [m, m, rad] per window that do not count (sway)
    min_translation: 0.5    # [m] coherent travel along dx (dy) for column dx (dy) of M
    min_rotation: 0.5       # [rad] coherent turning for column dyaw
    min_singular_value: 0.05  # collinear inputs (arcs of one curvature only) below this
    outlier_sigma: 5.0      # noise fit: residuals beyond this many sigma are left out
    min_distance_for_noise: 0.01  # [m] z/roll/pitch noise from increments at least this long
    sigma_floor: [0.0002, 0.0002, 0.0002]  # [m, m, rad] floor of the weights of the drift fit
    prior_noise_matrix: [[0.15, 0.02, 0.02], [0.05, 0.1, 0.02], [0.1, 0.05, 0.2]]  # weights of the first pass
    max_iterations: 100
# channels: {odometry: ODOMETRY, ground_truth: GROUND_TRUTH, joint_state: JOINT_STATE, imu: IMU, foot_contact: FOOT_CONTACT}
