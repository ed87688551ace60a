# Every folder here is one executable: apps/hmcl-NAME/ builds hmcl-NAME.
file(GLOB app_dirs LIST_DIRECTORIES true "${CMAKE_CURRENT_SOURCE_DIR}/hmcl-*")
foreach(dir IN LISTS app_dirs)
  if(EXISTS "${dir}/CMakeLists.txt")
    add_subdirectory(${dir})
  endif()
endforeach()
