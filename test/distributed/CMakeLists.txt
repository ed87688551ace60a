hmcl_add_test(test_launch SOURCES test_launch.cpp LIBS hmcl::launch hmcl::core)
hmcl_add_test(test_replay SOURCES test_replay.cpp LIBS hmcl::core)

# Two hosts in network namespaces (root only; skipped otherwise). Runs the real apps.
hmcl_add_test(test_two_hosts SOURCES test_two_hosts.cpp LIBS hmcl::core)
add_dependencies(test_two_hosts hmcl-sim hmcl-odometry hmcl-localize hmcl-launch hmcl-record)

# Figures of a soak / kill -9 run from its recording (scripts/soak.sh); a tool, not a test.
add_executable(hmcl_soak_figures soak_figures.cpp)
target_link_libraries(hmcl_soak_figures PRIVATE hmcl::core hmcl::msgs)
hmcl_target_warnings(hmcl_soak_figures)
