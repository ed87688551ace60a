hmcl_add_benchmark(bench_localization SOURCES bench_localization.cpp LIBS hmcl::localization hmcl::map ${OCTOMAP_LIBRARIES})
