# Two levels joined by a staircase: a lower hall (z = 0) and an upper level (z = 0.32 m) reached by
# 8 steps of 4 cm rise and 14 cm run between x = 2.0 and x = 3.12. Units: metres, degrees.
world:
  name: two_level
  wall_height: 2.5
  floors:
    - {name: lower_floor, min: [-0.5, -0.5], max: [3.15, 5.5], z: 0.0, thickness: 0.1}
    - {name: upper_level, min: [3.12, -0.5], max: [9.5, 5.5], z: 0.32, thickness: 0.42}
  staircases:
    - {name: stairs, start: [2.0, 2.5, 0.0], yaw_deg: 0, width: 1.0, steps: 8, rise: 0.04, run: 0.14}
  walls:
    - {from: [0.0, 0.0], to: [9.0, 0.0], z: 0.0, height: 2.8}
    - {from: [9.0, 0.0], to: [9.0, 5.0], z: 0.0, height: 2.8}
    - {from: [9.0, 5.0], to: [0.0, 5.0], z: 0.0, height: 2.8}
    - {from: [0.0, 5.0], to: [0.0, 0.0], z: 0.0, height: 2.8}
    - {name: upper_partition, from: [6.5, 5.0], to: [6.5, 3.2], z: 0.32, height: 2.0}
    - {name: railing_south, from: [3.15, 1.9], to: [3.15, 0.0], z: 0.32, height: 0.9, thickness: 0.05}
  boxes:
    - {name: lower_cabinet, min: [0.1, 0.1, 0.0], max: [1.3, 0.6, 0.9]}
    - {name: lower_crate, center: [0.9, 4.3, 0.25], size: [0.6, 0.6, 0.5], yaw_deg: 15}
    - {name: lower_column, min: [1.6, 3.6, 0.0], max: [1.9, 3.9, 2.5]}
    - {name: upper_desk, min: [7.3, 0.2, 0.32], max: [8.8, 1.0, 1.07]}
    - {name: upper_shelf, min: [8.5, 2.0, 0.32], max: [8.9, 4.0, 2.0]}
    - {name: upper_box, center: [5.2, 4.2, 0.52], size: [0.5, 0.5, 0.4], yaw_deg: 30}
    - {name: upper_bench, min: [4.6, 0.2, 0.32], max: [6.0, 0.6, 0.77]}
