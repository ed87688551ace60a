# A real map as the world: the OctoMap of building 079 of the University of Freiburg (8 cm voxels,
# third-party data in ../shared). Rays end on the faces of its occupied voxels.
world:
  name: geb079
  octomap: ../../../shared/data/maps/geb079.bt
  floor_z: 0.0   # the corridor floor; the map's floor voxels have holes and 8 cm steps
