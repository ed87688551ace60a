# A project outside hmcl, built against an installed hmcl (test/install/install_consumer.sh).
cmake_minimum_required(VERSION 3.16)
project(hmcl_consumer LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(hmcl 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE hmcl::localization hmcl::core)
target_compile_definitions(consumer PRIVATE HMCL_DATA="${hmcl_DATA_DIR}")
