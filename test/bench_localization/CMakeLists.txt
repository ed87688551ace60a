hmcl_add_benchmark(bench_localization SOURCES bench_localization.cpp LIBS hmcl::localization hmcl::map hmcl::sim hmcl::core ${OCTOMAP_LIBRARIES})
