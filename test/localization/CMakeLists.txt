if(NOT TARGET hmcl_localization)
  return()
endif()
hmcl_add_test(test_localization_steps
  SOURCES test_filter_steps.cpp
  LIBS hmcl::localization)
hmcl_add_test(test_localizer_synthetic
  SOURCES test_localizer_synthetic.cpp
  LIBS hmcl::localization hmcl::map)
