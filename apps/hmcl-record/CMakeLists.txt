add_executable(hmcl-record main.cpp)
target_link_libraries(hmcl-record PRIVATE hmcl::core CLI11::CLI11)
hmcl_target_warnings(hmcl-record)
