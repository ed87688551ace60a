hmcl_add_test(test_calibration
  SOURCES test_drift_calibration.cpp test_increments.cpp
  LIBS hmcl::calibration)

# End to end through the real binaries (hmcl-sim -> hmcl-odometry -> hmcl-calibrate).
if(TARGET hmcl-sim AND TARGET hmcl-odometry)
  hmcl_add_test(test_calibrate_app
    SOURCES test_calibrate_app.cpp
    LIBS hmcl::core hmcl::msgs)
  add_dependencies(test_calibrate_app hmcl-calibrate hmcl-sim hmcl-odometry)
  if(TARGET hmcl-localize)
    add_dependencies(test_calibrate_app hmcl-localize)
  endif()
endif()

# The localization reads the calibration's output as written.
if(TARGET hmcl::localization)
  hmcl_add_test(test_calibration_localization_config
    SOURCES test_localization_config.cpp
    LIBS hmcl::calibration hmcl::localization)
endif()
