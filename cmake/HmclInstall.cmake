# `cmake --install BUILD --prefix P`: the apps (P/bin), the libraries and headers (P/lib,
# P/include), the configs (P/share/hmcl/config), the lcm-spy wrapper and types jar, and a CMake
# package so that another project can `find_package(hmcl)` and link `hmcl::localization` etc.
# Apps find their data relative to themselves (hmcl/core/data_paths.hpp): P/share/hmcl when
# installed, BUILD/share/hmcl (a link to the source's config/) in the build tree.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

file(MAKE_DIRECTORY "${CMAKE_BINARY_DIR}/share/hmcl")
file(CREATE_LINK "${CMAKE_SOURCE_DIR}/config" "${CMAKE_BINARY_DIR}/share/hmcl/config" SYMBOLIC)

# Every module library (and the generated message types), exported as hmcl::<module>.
# (every hmcl_* library a module folder defines, e.g. hmcl_config and hmcl_core from modules/core)
set(hmcl_export_targets hmcl_msgs)
foreach(module IN LISTS HMCL_MODULES)
  if(NOT IS_DIRECTORY "${CMAKE_SOURCE_DIR}/modules/${module}")
    continue()
  endif()
  get_property(module_targets DIRECTORY "${CMAKE_SOURCE_DIR}/modules/${module}" PROPERTY BUILDSYSTEM_TARGETS)
  foreach(target IN LISTS module_targets)
    get_target_property(type ${target} TYPE)
    if(target MATCHES "^hmcl_" AND type MATCHES "LIBRARY")
      list(APPEND hmcl_export_targets ${target})
    endif()
  endforeach()
endforeach()

# Include folders of the build tree are BUILD_INTERFACE only; installed code finds P/include.
foreach(target IN LISTS hmcl_export_targets)
  string(REGEX REPLACE "^hmcl_" "" export_name ${target})
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${export_name})
  foreach(property INTERFACE_INCLUDE_DIRECTORIES INTERFACE_SYSTEM_INCLUDE_DIRECTORIES)
    get_target_property(dirs ${target} ${property})
    if(NOT dirs)
      continue()
    endif()
    set(rewritten "")
    foreach(dir IN LISTS dirs)
      if(dir MATCHES "^(${CMAKE_SOURCE_DIR}|${CMAKE_BINARY_DIR})")
        list(APPEND rewritten "$<BUILD_INTERFACE:${dir}>")
      else()
        list(APPEND rewritten "${dir}")
      endif()
    endforeach()
    list(APPEND rewritten "$<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>")
    set_target_properties(${target} PROPERTIES ${property} "${rewritten}")
  endforeach()
endforeach()

install(TARGETS ${hmcl_export_targets} EXPORT hmclTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
foreach(module IN LISTS HMCL_MODULES)
  # A module's second library keeps its headers in a subfolder (modules/localization/node/include).
  file(GLOB include_dirs LIST_DIRECTORIES true "${CMAKE_SOURCE_DIR}/modules/${module}/include"
       "${CMAKE_SOURCE_DIR}/modules/${module}/*/include")
  foreach(dir IN LISTS include_dirs)
    if(IS_DIRECTORY "${dir}")
      install(DIRECTORY "${dir}/" DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
    endif()
  endforeach()
endforeach()
# The lcm-gen headers (msgs/CMakeLists.txt writes them to BUILD/msgs/cpp/hmcl/).
install(DIRECTORY "${CMAKE_BINARY_DIR}/msgs/cpp/hmcl" DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY "${CMAKE_SOURCE_DIR}/config/" DESTINATION ${CMAKE_INSTALL_DATADIR}/hmcl/config)

# The apps: every apps/hmcl-* target; in the build tree also linked into BUILD/bin, so that
# `export PATH="$PWD/build/bin:$PATH"` gives the installed command names.
file(MAKE_DIRECTORY "${CMAKE_BINARY_DIR}/bin")
file(GLOB app_dirs LIST_DIRECTORIES true "${CMAKE_SOURCE_DIR}/apps/hmcl-*")
foreach(dir IN LISTS app_dirs)
  get_filename_component(app ${dir} NAME)
  if(TARGET ${app})
    install(TARGETS ${app} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
    get_target_property(app_dir ${app} BINARY_DIR)  # where its executable is built (no output dir set)
    file(CREATE_LINK "${app_dir}/${app}" "${CMAKE_BINARY_DIR}/bin/${app}" SYMBOLIC)
  endif()
endforeach()

if(HMCL_LCMTYPES_JAR)
  set(HMCL_JAR_RELATIVE "../${CMAKE_INSTALL_DATADIR}/hmcl/java/hmcl_lcmtypes.jar")
  configure_file("${CMAKE_SOURCE_DIR}/scripts/hmcl-lcm-spy.in" "${CMAKE_BINARY_DIR}/install/hmcl-lcm-spy" @ONLY)
  install(PROGRAMS "${CMAKE_BINARY_DIR}/install/hmcl-lcm-spy" DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(FILES "${HMCL_LCMTYPES_JAR}" DESTINATION ${CMAKE_INSTALL_DATADIR}/hmcl/java)
endif()

set(HMCL_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/hmcl)
install(EXPORT hmclTargets NAMESPACE hmcl:: DESTINATION ${HMCL_CMAKE_DIR})
configure_package_config_file("${CMAKE_SOURCE_DIR}/cmake/hmclConfig.cmake.in"
  "${CMAKE_BINARY_DIR}/install/hmclConfig.cmake" INSTALL_DESTINATION ${HMCL_CMAKE_DIR})
write_basic_package_version_file("${CMAKE_BINARY_DIR}/install/hmclConfigVersion.cmake"
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES "${CMAKE_BINARY_DIR}/install/hmclConfig.cmake" "${CMAKE_BINARY_DIR}/install/hmclConfigVersion.cmake"
  DESTINATION ${HMCL_CMAKE_DIR})
