# A user's first hour (issue 14): inputs never destroyed, no silent empty runs, flags over files,
# --set, angle units, odometry-only scoring, honest messages — through the real binaries, and the
# core units behind them.
hmcl_add_test(test_first_hour_core
  SOURCES test_first_hour_core.cpp
  LIBS hmcl::core hmcl::msgs)

if(TARGET hmcl-sim AND TARGET hmcl-odometry AND TARGET hmcl-localize AND TARGET hmcl-eval AND TARGET hmcl-calibrate
   AND TARGET hmcl-launch AND TARGET hmcl-map-export)
  hmcl_add_test(test_first_hour_app
    SOURCES test_first_hour_app.cpp
    LIBS hmcl::core hmcl::msgs yaml-cpp)
  add_dependencies(test_first_hour_app hmcl-sim hmcl-odometry hmcl-localize hmcl-eval hmcl-calibrate hmcl-launch
                   hmcl-map-export)
endif()
