# hmcl-view: a Python (Rerun) viewer. The build generates the Python LCM types from msgs/*.lcm and
# writes the launcher build/hmcl-view (also build/bin/hmcl-view), which runs the package with the
# venv of scripts/install_deps.sh; `cmake --install` installs a relocatable one (below). Without its
# venv a launcher says what is missing and exits 3.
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

# The build tree's launcher: absolute paths into this build and source tree.
set(HMCL_VIEW_PYTHONPATH "${CMAKE_CURRENT_SOURCE_DIR}:${python_dir}")
set(HMCL_VIEW_LAUNCHER_VENV "${HMCL_VIEW_VENV}")
set(HMCL_MAP_EXPORT_EXE "${CMAKE_BINARY_DIR}/apps/hmcl-map-export/hmcl-map-export")
set(HMCL_VIEW_VENV_DOC "HMCL_VIEW_VENV of the build (${HMCL_VIEW_VENV})")
set(HMCL_VIEW_VENV_HINT "run: bash scripts/install_deps.sh")
set(HMCL_VIEW_LAUNCHER "${CMAKE_BINARY_DIR}/hmcl-view" CACHE INTERNAL "")
set(HMCL_VIEW_PYTHON_DIR "${python_dir}" CACHE INTERNAL "")
set(launcher_permissions OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
configure_file(hmcl-view.in "${HMCL_VIEW_LAUNCHER}" @ONLY FILE_PERMISSIONS ${launcher_permissions})
# build/bin holds every app under its installed name (cmake/HmclInstall.cmake).
file(MAKE_DIRECTORY "${CMAKE_BINARY_DIR}/bin")
file(CREATE_LINK "${HMCL_VIEW_LAUNCHER}" "${CMAKE_BINARY_DIR}/bin/hmcl-view" SYMBOLIC)

# `cmake --install`: P/bin/hmcl-view, the package and the generated types in P/share/hmcl/python,
# all found relative to the launcher ($here is its folder). The venv (not relocatable, 1 GB from
# PyPI) is not installed: $HMCL_VENV, else P/lib/hmcl/venv, made from the installed requirements.
include(GNUInstallDirs)
set(HMCL_VIEW_PYTHONPATH "$here/../${CMAKE_INSTALL_DATADIR}/hmcl/python")
set(HMCL_MAP_EXPORT_EXE "$here/hmcl-map-export")
set(HMCL_VIEW_LAUNCHER_VENV "$here/../${CMAKE_INSTALL_LIBDIR}/hmcl/venv")
set(HMCL_VIEW_VENV_DOC "PREFIX/${CMAKE_INSTALL_LIBDIR}/hmcl/venv")
set(HMCL_VIEW_VENV_HINT "make it: python3 -m venv $venv && $venv/bin/pip install -r $(realpath -m -s ${HMCL_VIEW_PYTHONPATH}/requirements.txt), or set HMCL_VENV to a venv with those packages (scripts/install_deps.sh of an hmcl checkout makes its .venv)")
configure_file(hmcl-view.in "${CMAKE_BINARY_DIR}/install/hmcl-view" @ONLY FILE_PERMISSIONS ${launcher_permissions})
install(PROGRAMS "${CMAKE_BINARY_DIR}/install/hmcl-view" DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY hmcl_view "${python_dir}/hmcl" DESTINATION ${CMAKE_INSTALL_DATADIR}/hmcl/python
        PATTERN __pycache__ EXCLUDE)
install(FILES requirements.txt DESTINATION ${CMAKE_INSTALL_DATADIR}/hmcl/python)
