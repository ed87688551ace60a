add_executable(hmcl-localize main.cpp)
target_link_libraries(hmcl-localize PRIVATE hmcl::localization hmcl::kinematics hmcl::map hmcl::core)
hmcl_target_warnings(hmcl-localize)
