# hmcl-view: a Python (Rerun) viewer. The build generates the Python LCM types from msgs/*.lcm and
# writes the launcher build/hmcl-view, which runs the package with the venv of
# scripts/install_deps.sh. Without that venv the launcher says so and exits non-zero.
set(HMCL_VIEW_VENV "${CMAKE_SOURCE_DIR}/.venv" CACHE PATH "Python venv with apps/hmcl-view/requirements.txt")
file(GLOB lcm_files CONFIGURE_DEPENDS "${CMAKE_SOURCE_DIR}/msgs/*.lcm")
set(python_dir "${CMAKE_CURRENT_BINARY_DIR}/python")
set(generated)
foreach(lcm_file IN LISTS lcm_files)
  get_filename_component(type_name "${lcm_file}" NAME_WE)
  list(APPEND generated "${python_dir}/hmcl/${type_name}.py")
endforeach()
add_custom_command(
  OUTPUT ${generated}
  COMMAND lcm-gen -p --ppath "${python_dir}" ${lcm_files}
  DEPENDS ${lcm_files}
  COMMENT "lcm-gen: Python types for hmcl-view"
  VERBATIM)
add_custom_target(hmcl_msgs_python ALL DEPENDS ${generated})
if(TARGET hmcl-map-export)
  add_dependencies(hmcl_msgs_python hmcl-map-export)
endif()

set(HMCL_VIEW_PYTHONPATH "${CMAKE_CURRENT_SOURCE_DIR}:${python_dir}")
set(HMCL_MAP_EXPORT_EXE "${CMAKE_BINARY_DIR}/apps/hmcl-map-export/hmcl-map-export")
set(HMCL_VIEW_LAUNCHER "${CMAKE_BINARY_DIR}/hmcl-view" CACHE INTERNAL "")
set(HMCL_VIEW_PYTHON_DIR "${python_dir}" CACHE INTERNAL "")
configure_file(hmcl-view.in "${HMCL_VIEW_LAUNCHER}" @ONLY
               FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE
                                WORLD_READ WORLD_EXECUTE)
