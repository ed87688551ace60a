# nao_laser.yaml with KLD-sampling: the particle count adapts to the spread of the particles
# (Fox 2003). Global localization starts at max_particles; tracking runs near min_particles.
include: [nao_laser.yaml]
filter:
  global_particles_per_m2: 0   # KLD-sampling sizes the global start itself (max_particles)
  resample:
    kld:
      enabled: true
      epsilon: 0.05        # KL distance bound ...
      delta: 0.01          # ... with probability 1 - delta
      bin_xy: 0.1          # [m]
      bin_yaw: 0.1745      # [rad] (10°)
      bin_z: 0.5           # [m] separates the levels of a multi-level map
      min_particles: 200
      max_particles: 20000
