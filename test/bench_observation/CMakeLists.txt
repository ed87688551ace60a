hmcl_add_benchmark(bench_observation SOURCES bench_observation.cpp LIBS hmcl::observation ${PCL_LIBRARIES} mrpt::maps)
if(TARGET bench_observation)
  target_include_directories(bench_observation SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
endif()
