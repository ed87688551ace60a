# LCM message types of package `hmcl`, generated at build time (generated code is not committed).
file(GLOB HMCL_LCM_FILES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.lcm")
set(HMCL_MSGS_CPP_DIR "${CMAKE_CURRENT_BINARY_DIR}/cpp")

set(generated_headers)
foreach(lcm_file IN LISTS HMCL_LCM_FILES)
  get_filename_component(type_name "${lcm_file}" NAME_WE)
  list(APPEND generated_headers "${HMCL_MSGS_CPP_DIR}/hmcl/${type_name}.hpp")
endforeach()

# --cpp-std=c++11: lcm-gen's default output declares constants that g++ 12 rejects.
add_custom_command(
  OUTPUT ${generated_headers}
  COMMAND lcm-gen --cpp --cpp-std=c++11 --cpp-hpath "${HMCL_MSGS_CPP_DIR}" ${HMCL_LCM_FILES}
  DEPENDS ${HMCL_LCM_FILES}
  COMMENT "lcm-gen: C++ headers for ${CMAKE_CURRENT_SOURCE_DIR}"
  VERBATIM)
add_custom_target(hmcl_msgs_cpp DEPENDS ${generated_headers})

add_library(hmcl_msgs INTERFACE)
add_dependencies(hmcl_msgs hmcl_msgs_cpp)
# SYSTEM: generated code is not ours to keep warning-free.
target_include_directories(hmcl_msgs SYSTEM INTERFACE "${HMCL_MSGS_CPP_DIR}")
target_link_libraries(hmcl_msgs INTERFACE PkgConfig::LCM)
# lcm_coretypes.h decodes float/double fields through int32_t*/int64_t* casts, which breaks strict
# aliasing: at -O3 g++ 12 then reads a value-initialized message's float fields back as 0.
target_compile_options(hmcl_msgs INTERFACE -fno-strict-aliasing)
add_library(hmcl::msgs ALIAS hmcl_msgs)

# Java jar of the types for lcm-spy, when a JDK and lcm.jar are present.
find_package(Java COMPONENTS Development QUIET)
find_file(LCM_JAR lcm.jar PATHS /usr/share/java /usr/local/share/java NO_DEFAULT_PATH)
if(Java_FOUND AND LCM_JAR)
  set(java_dir "${CMAKE_CURRENT_BINARY_DIR}/java")
  set(jar_file "${CMAKE_BINARY_DIR}/hmcl_lcmtypes.jar")
  add_custom_command(
    OUTPUT "${jar_file}"
    COMMAND ${CMAKE_COMMAND} -E rm -rf "${java_dir}"
    COMMAND ${CMAKE_COMMAND} -E make_directory "${java_dir}/src" "${java_dir}/classes"
    COMMAND lcm-gen --java --jpath "${java_dir}/src" ${HMCL_LCM_FILES}
    COMMAND ${CMAKE_COMMAND} -DJAVAC=${Java_JAVAC_EXECUTABLE} -DLCM_JAR=${LCM_JAR}
            -DSRC_DIR=${java_dir}/src -DOUT_DIR=${java_dir}/classes
            -P "${CMAKE_CURRENT_SOURCE_DIR}/compile_java.cmake"
    COMMAND ${Java_JAR_EXECUTABLE} cf "${jar_file}" -C "${java_dir}/classes" .
    DEPENDS ${HMCL_LCM_FILES} "${CMAKE_CURRENT_SOURCE_DIR}/compile_java.cmake"
    COMMENT "lcm-gen + javac: ${jar_file}"
    VERBATIM)
  add_custom_target(hmcl_msgs_jar ALL DEPENDS "${jar_file}")
  set(HMCL_LCMTYPES_JAR "${jar_file}" CACHE INTERNAL "")
  set(HMCL_JAR_RELATIVE "hmcl_lcmtypes.jar")  # beside the build tree's wrapper
  configure_file("${CMAKE_SOURCE_DIR}/scripts/hmcl-lcm-spy.in" "${CMAKE_BINARY_DIR}/hmcl-lcm-spy" @ONLY
                 FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE
                                  WORLD_READ WORLD_EXECUTE)
else()
  message(STATUS "hmcl: no JDK or lcm.jar; the Java type jar and hmcl-lcm-spy are not built")
endif()
