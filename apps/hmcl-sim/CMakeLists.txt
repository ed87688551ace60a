add_executable(hmcl-sim main.cpp)
target_link_libraries(hmcl-sim PRIVATE hmcl::sim_log CLI11::CLI11)
hmcl_target_warnings(hmcl-sim)

# `cmake --build BUILD --target sim_maps`: the maps of the simulated worlds in BUILD/maps/
# (OctoMap .bt at 5 cm and point cloud .pcd), exported from surface samples by hmcl-sim.
set(sim_map_outputs "")
foreach(world office two_level large_floor)
  set(bt ${CMAKE_BINARY_DIR}/maps/${world}.bt)
  set(pcd ${CMAKE_BINARY_DIR}/maps/${world}.pcd)
  add_custom_command(OUTPUT ${bt} ${pcd}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_BINARY_DIR}/maps
    COMMAND hmcl-sim --world ${HMCL_SOURCE_DIR}/config/worlds/${world}.yaml --map-out ${bt} --cloud-out ${pcd}
    DEPENDS hmcl-sim ${HMCL_SOURCE_DIR}/config/worlds/${world}.yaml ${HMCL_SOURCE_DIR}/config/sim/default.yaml
    COMMENT "hmcl-sim: maps of ${world}")
  list(APPEND sim_map_outputs ${bt} ${pcd})
endforeach()
add_custom_target(sim_maps DEPENDS ${sim_map_outputs})
