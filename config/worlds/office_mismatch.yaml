# The office as it is months after its map (office.yaml) was made: furniture added and removed,
# the door open (closed when mapped), two people walking through, a glass pane that returns
# nothing. The localizer gets the map of office.yaml; the sensors see this. Units: metres, degrees.
# See docs/simulator.md, "Worlds that differ from their maps".
world:
  name: office_mismatch
  base: office.yaml                 # the mapped world (relative to this file)
  unmapped:                         # in the world, not in the map
    - {name: box_stack, min: [1.2, 3.0, 0.0], max: [1.8, 3.6, 1.1]}
    - {name: new_cabinet, min: [5.2, 0.1, 0.0], max: [5.9, 0.6, 1.2]}
    - {name: whiteboard, center: [6.4, 2.6, 0.9], size: [0.06, 1.4, 1.8], yaw_deg: 10}
    - {name: crates_east, min: [7.45, 1.3, 0.0], max: [7.95, 2.7, 1.2]}
  removed: [carton, bin]            # boxes of office.yaml still in the map, gone from the world
  map_only:                         # solid in the map, empty in the world
    - {name: door_closed_in_map, min: [4.0, 5.95, 0.0], max: [5.0, 6.05, 2.1]}
  glass:                            # in map and world; beams reaching it return nothing
    - {name: glass_pane_west, min: [0.05, 0.9, 0.0], max: [0.1, 2.5, 2.2]}
  people:                           # back and forth along their path, never in the map
    - {name: visitor, path: [[2.6, 2.7], [2.6, 5.0], [1.0, 5.0]], speed: 0.6}   # people do not avoid the robot
    - {name: colleague, path: [[7.0, 5.0], [4.8, 3.8], [6.8, 1.5]], speed: 0.5, start_offset: 1.0}
