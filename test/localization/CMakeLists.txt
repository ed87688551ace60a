hmcl_add_test(test_localization_steps
  SOURCES test_filter_steps.cpp
  LIBS hmcl::localization)
hmcl_add_test(test_localization_custom_term
  SOURCES test_custom_term.cpp
  LIBS hmcl::localization)
hmcl_add_test(test_localizer_synthetic
  SOURCES test_localizer_synthetic.cpp
  LIBS hmcl::localization hmcl::map)

hmcl_add_test(test_localize_sim
  SOURCES test_localize_sim.cpp
  LIBS hmcl::localization hmcl::localization_node hmcl::core)
target_compile_definitions(test_localize_sim PRIVATE
  HMCL_SIM_EXE="$<TARGET_FILE:hmcl-sim>"
  HMCL_ODOMETRY_EXE="$<TARGET_FILE:hmcl-odometry>"
  HMCL_LOCALIZE_EXE="$<TARGET_FILE:hmcl-localize>")
add_dependencies(test_localize_sim hmcl-sim hmcl-odometry hmcl-localize)

hmcl_add_test(test_resume_state
  SOURCES test_resume_state.cpp
  LIBS hmcl::localization_node)

hmcl_add_test(test_odometry_restart
  SOURCES test_odometry_restart.cpp
  LIBS hmcl::localization_node)
