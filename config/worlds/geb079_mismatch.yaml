# Building 079 as it is on another day than its map (geb079.yaml, the real OctoMap): two doors
# closed in the map are open, two open ones closed, cabinets and a box pile in the corridor, three
# people, a glass door at the west end, and no returns from surfaces beyond 4.5 m (dark, grazing).
# For the corridor walk config/paths/geb079_corridor_5m.yaml (y = -0.6, x = -5 ... 0). See
# docs/simulator.md, "Worlds that differ from their maps".
world:
  name: geb079_mismatch
  base: geb079.yaml
  map_only:                         # doors closed in the map, open now: the wall voxels there are removed
    - {name: north_door_open, min: [-3.6, 0.9, 0.05], max: [-2.7, 1.5, 2.0]}
    - {name: south_door_open, min: [-2.0, -1.6, 0.05], max: [-1.1, -1.0, 2.0]}
  unmapped:                         # in the world, not in the map
    - {name: south_door_closed_w, min: [-5.7, -1.36, 0.0], max: [-5.1, -1.28, 2.0]}
    - {name: south_door_closed_e, min: [2.5, -1.32, 0.0], max: [3.1, -1.24, 2.0]}
    - {name: cabinet_north, min: [-4.8, 0.55, 0.0], max: [-3.9, 1.0, 1.2]}
    - {name: cabinet_south, min: [-2.4, -1.25, 0.0], max: [-0.6, -0.95, 1.0]}
    - {name: box_pile, min: [0.5, 0.3, 0.0], max: [1.1, 0.9, 0.9]}
  glass:
    - {name: glass_door_west, min: [-6.15, -1.2, 0.0], max: [-6.1, 1.0, 2.2]}
  people:
    - {name: walking_west, path: [[4.0, 0.3], [-6.0, 0.3]], speed: 0.9}
    - {name: crossing, path: [[-1.5, -1.1], [-1.5, 0.9]], speed: 0.5}
    - {name: chatting, path: [[2.0, -0.5], [2.4, -0.2]], speed: 0.2}
  no_return_beyond: 4.5
