hmcl_add_test(test_core
  SOURCES test_messages.cpp test_message_checks.cpp test_config.cpp test_process.cpp test_gaps.cpp test_geometry.cpp test_recorder.cpp
  LIBS hmcl::core hmcl::geometry)

# The lcm-spy wrapper must start on Java 17 (Debian's passes -Xincgc, which Java 17 rejects) and
# load hmcl's 10 types; headless, it gets as far as needing a display.
if(HMCL_LCMTYPES_JAR)
  add_test(NAME LcmSpyWrapper.StartsOnJava17WithHmclTypes
           COMMAND ${CMAKE_COMMAND} -E env --unset=DISPLAY timeout 60 ${CMAKE_BINARY_DIR}/hmcl-lcm-spy)
  set_tests_properties(LcmSpyWrapper.StartsOnJava17WithHmclTypes PROPERTIES
    PASS_REGULAR_EXPRESSION "Found 10 LCM types"
    FAIL_REGULAR_EXPRESSION "Unrecognized VM option;Could not create the Java Virtual Machine")
endif()
