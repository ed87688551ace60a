hmcl_add_test(test_calibration
  SOURCES test_drift_calibration.cpp test_increments.cpp
  LIBS hmcl::calibration)

# End to end through the real binaries (hmcl-sim -> hmcl-odometry -> hmcl-calibrate).
hmcl_add_test(test_calibrate_app
  SOURCES test_calibrate_app.cpp
  LIBS hmcl::core hmcl::msgs yaml-cpp)
add_dependencies(test_calibrate_app hmcl-calibrate hmcl-sim hmcl-odometry hmcl-localize)

# The localization reads the calibration's output as written.
hmcl_add_test(test_calibration_localization_config
  SOURCES test_localization_config.cpp
  LIBS hmcl::calibration hmcl::localization)
