# Fuzz harnesses (see harness.hpp). The entry functions are one library; test_fuzz_replay (gtest, any
# compiler) replays corpus/ and crashers/ through them in ctest; with HMCL_BUILD_FUZZERS=ON (clang,
# scripts/fuzz.sh) every harness is also a libFuzzer binary fuzz_<name>.
# harnesses.txt lists them (also read by scripts/fuzz.sh); harness.hpp's HMCL_FUZZ_TARGETS must match.
file(STRINGS harnesses.txt HMCL_FUZZ_NAMES)
set(harness_sources)
foreach(name IN LISTS HMCL_FUZZ_NAMES)
  list(APPEND harness_sources targets/${name}.cpp)
endforeach()
add_library(hmcl_fuzz_harnesses STATIC harness.cpp pipeline.cpp eval_log.cpp maps.cpp ${harness_sources})
target_include_directories(hmcl_fuzz_harnesses PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hmcl_fuzz_harnesses PUBLIC
  hmcl::odometry_module hmcl::localization_node hmcl::localization hmcl::observation hmcl::map hmcl::eval_log hmcl::core hmcl::msgs)
target_compile_definitions(hmcl_fuzz_harnesses PRIVATE HMCL_SOURCE_DIR="${HMCL_SOURCE_DIR}")
hmcl_target_warnings(hmcl_fuzz_harnesses)

if(HMCL_BUILD_TESTS AND COMMAND hmcl_add_test)
  hmcl_add_test(test_fuzz_replay SOURCES test_fuzz_replay.cpp LIBS hmcl_fuzz_harnesses)
endif()

if(HMCL_BUILD_FUZZERS)
  foreach(name IN LISTS HMCL_FUZZ_NAMES)
    add_executable(fuzz_${name} fuzz_main.cpp)
    target_compile_definitions(fuzz_${name} PRIVATE HMCL_FUZZ_TARGET=${name})
    target_link_libraries(fuzz_${name} PRIVATE hmcl_fuzz_harnesses)
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
    hmcl_target_warnings(fuzz_${name})
  endforeach()
  add_custom_target(hmcl_fuzzers)
  foreach(name IN LISTS HMCL_FUZZ_NAMES)
    add_dependencies(hmcl_fuzzers fuzz_${name})
  endforeach()
endif()

# Seed corpus maker (scripts/fuzz.sh --make-seeds); not part of the default build.
add_executable(hmcl_fuzz_make_seeds EXCLUDE_FROM_ALL make_seeds.cpp)
target_link_libraries(hmcl_fuzz_make_seeds PRIVATE hmcl::map hmcl::core hmcl::msgs ${PCL_LIBRARIES} ${OCTOMAP_LIBRARIES})
target_include_directories(hmcl_fuzz_make_seeds PRIVATE ${PCL_INCLUDE_DIRS})
