hmcl_add_test(test_calibration
  SOURCES test_drift_calibration.cpp
  LIBS hmcl::calibration)
