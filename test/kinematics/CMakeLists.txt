hmcl_add_test(test_kinematics SOURCES test_robot_model.cpp LIBS hmcl::kinematics)
hmcl_add_benchmark(bench_kinematics SOURCES bench_kinematics.cpp LIBS hmcl::kinematics)
