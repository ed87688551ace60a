add_executable(hmcl-localize main.cpp)
target_link_libraries(hmcl-localize PRIVATE hmcl::localization_node hmcl::core)
hmcl_target_warnings(hmcl-localize)
