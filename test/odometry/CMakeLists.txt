hmcl_add_test(test_odometry SOURCES test_walking_odometry.cpp synthetic_walk.cpp LIBS hmcl::odometry)
