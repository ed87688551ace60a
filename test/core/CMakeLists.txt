hmcl_add_test(test_core
  SOURCES test_messages.cpp test_config.cpp test_process.cpp
  LIBS hmcl::core)
