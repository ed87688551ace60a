hmcl_add_test(test_eval
  SOURCES test_evaluation.cpp
  LIBS hmcl::eval)
