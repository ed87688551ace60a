# hmcl_add_test(NAME SOURCES a.cpp b.cpp LIBS hmcl::x ...): one GoogleTest binary, tests found by ctest.
include(GoogleTest)
# Per test [s]; scripts/sanitize.sh raises it (under ASan+UBSan on a loaded machine a test can take 5× longer).
set(HMCL_TEST_TIMEOUT 600 CACHE STRING "ctest timeout of each GoogleTest test [s]")
function(hmcl_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main GTest::gmock)
  target_compile_definitions(${name} PRIVATE
    HMCL_SHARED_DATA_DIR="${HMCL_SHARED_DATA_DIR}"
    HMCL_SOURCE_DIR="${HMCL_SOURCE_DIR}"
    HMCL_BINARY_DIR="${CMAKE_BINARY_DIR}")
  hmcl_target_warnings(${name})
  # The binary's name as a label: `ctest -L` picks tests by binary (scripts/sanitize.sh --ci).
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT ${HMCL_TEST_TIMEOUT} LABELS ${name})
endfunction()

# hmcl_add_benchmark(NAME SOURCES ... LIBS ...): a Google Benchmark binary (not run by ctest).
function(hmcl_add_benchmark name)
  if(NOT HMCL_BUILD_BENCHMARKS)
    return()
  endif()
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} benchmark::benchmark)
  target_compile_definitions(${name} PRIVATE HMCL_SHARED_DATA_DIR="${HMCL_SHARED_DATA_DIR}" HMCL_SOURCE_DIR="${HMCL_SOURCE_DIR}")
  hmcl_target_warnings(${name})
endfunction()

file(GLOB test_dirs LIST_DIRECTORIES true "${CMAKE_CURRENT_SOURCE_DIR}/*")
foreach(dir IN LISTS test_dirs)
  if(IS_DIRECTORY "${dir}")
    if(NOT EXISTS "${dir}/CMakeLists.txt")
      message(FATAL_ERROR "hmcl: test folder ${dir} has no CMakeLists.txt; its tests would not run")
    endif()
    add_subdirectory(${dir})
  endif()
endforeach()
