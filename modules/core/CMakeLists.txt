# Two libraries:
#  hmcl::config  YAML config, channel names, diagnostics, gap counting: what algorithm libraries
#                may use. Links neither LCM nor CLI11; yaml-cpp is private (not in its headers).
#  hmcl::core    the LCM runtime of apps: Bus, ModuleProcess, log reading/writing (LCM, CLI11).
add_library(hmcl_config
  src/channels.cpp
  src/config.cpp
  src/data_paths.cpp
  src/log_sniff.cpp
  src/output_file.cpp
  src/diagnostics.cpp
  src/gaps.cpp
  src/stream_clock.cpp)
add_library(hmcl::config ALIAS hmcl_config)
target_include_directories(hmcl_config PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hmcl_config PUBLIC Eigen3::Eigen PRIVATE yaml-cpp)
hmcl_target_warnings(hmcl_config)

add_library(hmcl_core
  src/bus.cpp
  src/config_overrides.cpp
  src/lcm_log.cpp
  src/lcm_url.cpp
  src/message_checks.cpp
  src/process.cpp
  src/recorder.cpp)
add_library(hmcl::core ALIAS hmcl_core)
target_include_directories(hmcl_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hmcl_core PUBLIC hmcl::config hmcl::msgs PkgConfig::LCM Eigen3::Eigen CLI11::CLI11
  PRIVATE yaml-cpp)  # config_overrides.cpp builds the --set layer as YAML
hmcl_target_warnings(hmcl_core)
