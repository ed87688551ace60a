# An office room of 8 m x 6 m with desks, chairs, a table, shelves, a cabinet, a pillar and a
# carton; a door in the north wall. Units: metres, degrees. See docs/simulator.md.
world:
  name: office
  wall_height: 2.5
  wall_thickness: 0.1
  floors:
    - {name: floor, min: [-0.5, -0.5], max: [8.5, 6.5], z: 0.0, thickness: 0.1}
  walls:
    - {from: [0.0, 0.0], to: [8.0, 0.0]}
    - {from: [8.0, 0.0], to: [8.0, 6.0]}
    - {from: [8.0, 6.0], to: [5.0, 6.0]}    # door between x = 4 and x = 5
    - {from: [4.0, 6.0], to: [0.0, 6.0]}
    - {from: [0.0, 6.0], to: [0.0, 0.0]}
  boxes:
    - {name: desk_sw_top, min: [0.3, 0.1, 0.71], max: [1.9, 0.9, 0.75]}
    - {name: desk_sw_leg0, min: [0.30, 0.10, 0.0], max: [0.35, 0.15, 0.71]}
    - {name: desk_sw_leg1, min: [1.85, 0.10, 0.0], max: [1.90, 0.15, 0.71]}
    - {name: desk_sw_leg2, min: [0.30, 0.85, 0.0], max: [0.35, 0.90, 0.71]}
    - {name: desk_sw_leg3, min: [1.85, 0.85, 0.0], max: [1.90, 0.90, 0.71]}
    - {name: desk_se_top, min: [6.0, 0.1, 0.71], max: [7.7, 0.9, 0.75]}
    - {name: desk_se_leg0, min: [6.00, 0.10, 0.0], max: [6.05, 0.15, 0.71]}
    - {name: desk_se_leg1, min: [7.65, 0.10, 0.0], max: [7.70, 0.15, 0.71]}
    - {name: desk_se_leg2, min: [6.00, 0.85, 0.0], max: [6.05, 0.90, 0.71]}
    - {name: desk_se_leg3, min: [7.65, 0.85, 0.0], max: [7.70, 0.90, 0.71]}
    - {name: chair_sw_seat, min: [0.9, 0.95, 0.42], max: [1.35, 1.40, 0.46]}
    - {name: chair_sw_column, min: [1.10, 1.15, 0.0], max: [1.15, 1.20, 0.42]}
    - {name: chair_sw_base, min: [0.95, 1.00, 0.0], max: [1.30, 1.35, 0.05]}
    - {name: chair_sw_back, min: [0.9, 1.36, 0.46], max: [1.35, 1.40, 0.9]}
    - {name: chair_se_seat, min: [6.6, 0.95, 0.42], max: [7.05, 1.40, 0.46]}
    - {name: chair_se_column, min: [6.80, 1.15, 0.0], max: [6.85, 1.20, 0.42]}
    - {name: chair_se_base, min: [6.65, 1.00, 0.0], max: [7.00, 1.35, 0.05]}
    - {name: chair_se_back, min: [6.6, 1.36, 0.46], max: [7.05, 1.40, 0.9]}
    - {name: table_top, min: [3.4, 2.6, 0.70], max: [4.6, 3.6, 0.74]}
    - {name: table_leg0, min: [3.40, 2.60, 0.0], max: [3.45, 2.65, 0.70]}
    - {name: table_leg1, min: [4.55, 2.60, 0.0], max: [4.60, 2.65, 0.70]}
    - {name: table_leg2, min: [3.40, 3.55, 0.0], max: [3.45, 3.60, 0.70]}
    - {name: table_leg3, min: [4.55, 3.55, 0.0], max: [4.60, 3.60, 0.70]}
    - {name: shelf_w, min: [0.05, 2.6, 0.0], max: [0.45, 4.6, 1.8]}
    - {name: cabinet_e, min: [7.45, 3.0, 0.0], max: [7.95, 4.2, 1.0]}
    - {name: pillar, min: [5.6, 4.4, 0.0], max: [5.9, 4.7, 2.5]}
    - {name: carton, center: [2.2, 5.3, 0.2], size: [0.5, 0.4, 0.4], yaw_deg: 20}
    - {name: bin, center: [7.6, 5.6, 0.2], size: [0.3, 0.3, 0.4], yaw_deg: 45}
    - {name: sofa, min: [2.8, 5.35, 0.0], max: [3.9, 5.95, 0.45]}
