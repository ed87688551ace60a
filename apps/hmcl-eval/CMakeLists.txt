add_executable(hmcl-eval main.cpp)
target_link_libraries(hmcl-eval PRIVATE hmcl::eval_log hmcl::geometry hmcl::map hmcl::core CLI11::CLI11)
hmcl_target_warnings(hmcl-eval)
