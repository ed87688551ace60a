# The real recording ../shared/data/real/fr079_first500.lcmlog through hmcl-localize and hmcl-eval.
if(TARGET hmcl-localize AND TARGET hmcl-eval)
  hmcl_add_test(test_real_log
    SOURCES test_real_log.cpp
    LIBS hmcl::core yaml-cpp)
  target_compile_definitions(test_real_log PRIVATE
    HMCL_LOCALIZE_EXE="$<TARGET_FILE:hmcl-localize>"
    HMCL_EVAL_EXE="$<TARGET_FILE:hmcl-eval>")
  add_dependencies(test_real_log hmcl-localize hmcl-eval)
endif()
