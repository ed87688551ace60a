# hmcl-odometry for hmcl's Nao: kinematic walking odometry over the support leg.
include: robot.yaml

odometry:
  # Support foot: "auto" uses FOOT_CONTACT forces once that channel has spoken and kinematics
  # (the lower sole, gravity-aligned with the IMU) before that; "contact" / "kinematics" force one.
  support_source: auto
  contact:
    # threshold: the reference changes when the other sole is the only one down (the Nao's rule
    # since the start, kept: see docs/odometry.md for load_share, the default, and flags).
    rule: threshold
    on_force_n: 15.0      # a sole is in contact once its force rises above this ...
    off_force_n: 8.0      # ... and leaves contact when it falls below this (hysteresis)
  kinematics:
    double_support_band_m: 0.002   # soles within this height of each other: both on the ground
    hysteresis_m: 0.001            # leave double support at band + hysteresis
  imu_max_age_s: 0.1      # an IMU sample older than this is not used for gravity alignment
