hmcl_add_test(test_eval
  SOURCES test_evaluation.cpp
  LIBS hmcl::eval hmcl::geometry)

hmcl_add_test(test_eval_app
  SOURCES test_eval_app.cpp
  LIBS hmcl::eval hmcl::core yaml-cpp)
target_compile_definitions(test_eval_app PRIVATE HMCL_EVAL_EXE="$<TARGET_FILE:hmcl-eval>")
add_dependencies(test_eval_app hmcl-eval)
