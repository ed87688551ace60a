# Every folder here is one executable: apps/hmcl-NAME/ builds hmcl-NAME.
file(GLOB app_dirs LIST_DIRECTORIES true "${CMAKE_CURRENT_SOURCE_DIR}/hmcl-*")
foreach(dir IN LISTS app_dirs)
  if(NOT EXISTS "${dir}/CMakeLists.txt")
    message(FATAL_ERROR "hmcl: ${dir} has no CMakeLists.txt (every apps/hmcl-NAME folder builds hmcl-NAME)")
  endif()
  add_subdirectory(${dir})
endforeach()
