hmcl_add_test(test_calibration
  SOURCES test_drift_calibration.cpp test_increments.cpp
  LIBS hmcl::calibration)

# End to end through the real binaries (hmcl-sim -> hmcl-odometry -> hmcl-calibrate).
if(TARGET hmcl-sim AND TARGET hmcl-odometry)
  hmcl_add_test(test_calibrate_app
    SOURCES test_calibrate_app.cpp
    LIBS hmcl::core hmcl::msgs)
  add_dependencies(test_calibrate_app hmcl-calibrate hmcl-sim hmcl-odometry)
endif()
