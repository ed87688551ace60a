# The installed tree works for another project: find_package(hmcl), hmcl::localization, configs.
add_test(NAME Install.ConsumerProjectBuildsAgainstAMovedInstall
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_consumer.sh ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR})
set_tests_properties(Install.ConsumerProjectBuildsAgainstAMovedInstall PROPERTIES
  TIMEOUT 600
  PASS_REGULAR_EXPRESSION "noise_matrix\\[0\\]\\[0\\] 0.15 z_noise_per_m 0.07.*installed tree OK")
