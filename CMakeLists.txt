cmake_minimum_required(VERSION 3.16)
# C is enabled because PCL's io component pulls VTK, whose targets need MPI::MPI_C.
project(hmcl VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(HMCL_BUILD_TESTS "Build the GoogleTest suite" ON)
option(HMCL_BUILD_BENCHMARKS "Build the Google Benchmark binaries" ON)
# libFuzzer binaries test/fuzz/fuzz_*; needs clang and -fsanitize=fuzzer-no-link everywhere (scripts/fuzz.sh).
option(HMCL_BUILD_FUZZERS "Build the libFuzzer harnesses (clang only)" OFF)

# Where the shared third-party test data lives (../shared/data beside the project root).
get_filename_component(HMCL_SHARED_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../shared/data" ABSOLUTE)
set(HMCL_SOURCE_DIR "${CMAKE_CURRENT_SOURCE_DIR}")

# ---- Dependencies (all Debian bookworm packages; see scripts/install_deps.sh) ----------------
find_package(PkgConfig REQUIRED)
pkg_check_modules(LCM REQUIRED IMPORTED_TARGET lcm)  # lcm 1.3.1 ships no CMake package
find_package(Threads REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED CONFIG)
find_package(MPI REQUIRED COMPONENTS C)  # before PCL: VTK's targets reference MPI::MPI_C
find_package(PCL 1.10 REQUIRED COMPONENTS common kdtree io)
find_package(octomap REQUIRED)
find_package(urdfdom REQUIRED)
find_package(Ceres REQUIRED)
find_package(mrpt-poses REQUIRED)
find_package(mrpt-bayes REQUIRED)
find_package(mrpt-maps REQUIRED)
find_package(mrpt-slam REQUIRED)
find_package(mrpt-random REQUIRED)
if(HMCL_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()
if(HMCL_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()

# Project-wide warnings, applied to hmcl's own targets only (not to generated or 3rd-party code).
function(hmcl_target_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wno-psabi)
endfunction()

# AddressSanitizer builds (scripts/sanitize.sh, scripts/fuzz.sh): under ASan Eigen allocates with its
# own aligned allocator (Eigen/src/Core/util/Memory.h: not when __SANITIZE_ADDRESS__), the prebuilt
# Ceres, PCL, MRPT with malloc; Ceres resized a matrix through our instance of Eigen's resize and
# freed it with plain free: "attempting free on address which was not malloc()-ed". The path every
# glibc build without ASan takes (malloc is 16-byte aligned; Eigen asserts it) keeps both sides alike.
string(TOUPPER "${CMAKE_BUILD_TYPE}" hmcl_build_type)
if("${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${hmcl_build_type}}" MATCHES "-fsanitize=[a-z,-]*address")
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
endif()

add_subdirectory(msgs)

# Modules in dependency order; a module may only use modules listed before it.
set(HMCL_MODULES geometry core kinematics odometry map observation sim localization calibration eval launch)
# Every module is required: a missing one is a configure error, never a silently smaller build.
foreach(module IN LISTS HMCL_MODULES)
  if(NOT EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/modules/${module}/CMakeLists.txt")
    message(FATAL_ERROR "hmcl: modules/${module}/CMakeLists.txt is missing (module '${module}' is required)")
  endif()
  add_subdirectory(modules/${module})
endforeach()

add_subdirectory(apps)
include(cmake/HmclInstall.cmake)

# Algorithm libraries take plain Eigen/MRPT types and YAML config; LCM, CLI11 (and the hmcl::core
# runtime that brings them) belong to apps and the LCM-side libraries. Checked here, loudly.
include(cmake/HmclLayering.cmake)
hmcl_check_layering(
  TARGETS hmcl::geometry hmcl::config hmcl::kinematics hmcl::odometry hmcl::map hmcl::observation hmcl::sim
          hmcl::motion_model hmcl::localization hmcl::calibration hmcl::eval
  FORBIDDEN hmcl::core hmcl::msgs PkgConfig::LCM CLI11::CLI11
  HEADER_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/modules")

if(HMCL_BUILD_TESTS)
  enable_testing()
  add_subdirectory(test)  # includes test/fuzz
elseif(HMCL_BUILD_FUZZERS)
  add_subdirectory(test/fuzz)
endif()
