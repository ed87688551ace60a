# Compiles every .java file below SRC_DIR against lcm.jar (the file list is only known after lcm-gen).
file(GLOB_RECURSE sources "${SRC_DIR}/*.java")
execute_process(COMMAND "${JAVAC}" -nowarn -source 8 -target 8 -cp "${LCM_JAR}" -d "${OUT_DIR}" ${sources}
                RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "javac failed (${rc})")
endif()
