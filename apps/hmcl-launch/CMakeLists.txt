add_executable(hmcl-launch main.cpp)
target_link_libraries(hmcl-launch PRIVATE hmcl::launch hmcl::core CLI11::CLI11)
hmcl_target_warnings(hmcl-launch)
