hmcl_add_test(test_odometry SOURCES test_walking_odometry.cpp synthetic_walk.cpp LIBS hmcl::odometry)
hmcl_add_test(test_support_rules SOURCES test_support_rules.cpp synthetic_walk.cpp LIBS hmcl::odometry)
hmcl_add_test(test_odometry_app SOURCES test_odometry_app.cpp synthetic_walk.cpp LIBS hmcl::odometry hmcl::core)
add_dependencies(test_odometry_app hmcl-odometry)
