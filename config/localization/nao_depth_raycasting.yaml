# Nao with the head depth camera, 3D ray casting.
include: [../robots/nao/robot.yaml, common.yaml]
sensors:
  depth: {min_range: 0.5, max_range: 4.5, voxel_size: 0.1, max_beams: 150}
observation:
  - {type: raycast, sensor: depth, sigma_hit: 0.05}
  - {type: height, sigma: 0.02}
  - {type: attitude, sigma_roll: 0.01, sigma_pitch: 0.01}
# Drift learning off: with the head depth camera alone it cost accuracy in the office sim (ray casting
# 2.85 -> 3.26 cm, y bias -1.2 -> -1.7 cm, though the drift it learned was right: the view's own bias
# had been offset by the odometry's); with the laser, or laser and depth fused, it helps.
motion:
  learn_drift: {enabled: false}
