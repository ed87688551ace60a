add_executable(hmcl-sim main.cpp)
target_link_libraries(hmcl-sim PRIVATE hmcl::sim CLI11::CLI11)
# The default simulation config lives in the source tree (config/sim/default.yaml).
target_compile_definitions(hmcl-sim PRIVATE HMCL_SOURCE_DIR="${HMCL_SOURCE_DIR}")
hmcl_target_warnings(hmcl-sim)
