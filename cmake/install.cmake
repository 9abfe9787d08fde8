# `cmake --install`: the public headers, the libraries wbe::core (and wbe::sim when built), a
# CMake package (find_package(wbe REQUIRED COMPONENTS core sim)), and the `wbe` program when the
# service is built. Only core/include, sim/include and yaml/include (with sim) are installed: no private header of core
# or sim (core/src, sim/src) and neither wbe::warnings nor the resolver reach the export.

set(WBE_INSTALL_CMAKEDIR "${CMAKE_INSTALL_LIBDIR}/cmake/wbe" CACHE STRING
    "Where cmake --install puts wbeConfig.cmake (relative to the prefix)")

set(_wbe_exported wbe_core)
set(WBE_BUILT_COMPONENTS core)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/core/include/wbe/core
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/wbe COMPONENT wbe_development
        FILES_MATCHING PATTERN "*.hpp")
if(TARGET wbe_sim)
  # wbe::sim's public headers name wbe::yaml's ConfigError, so wbe::yaml comes with it.
  list(APPEND _wbe_exported wbe_yaml wbe_sim)
  list(APPEND WBE_BUILT_COMPONENTS sim)
  foreach(_wbe_dir sim/include/wbe/sim yaml/include/wbe/yaml)
    install(DIRECTORY ${PROJECT_SOURCE_DIR}/${_wbe_dir}
            DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/wbe COMPONENT wbe_development
            FILES_MATCHING PATTERN "*.hpp")
  endforeach()
endif()

install(TARGETS ${_wbe_exported} EXPORT wbeTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT wbe_development
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT wbe_runtime
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT wbe_runtime)
install(EXPORT wbeTargets NAMESPACE wbe:: FILE wbeTargets.cmake
        DESTINATION ${WBE_INSTALL_CMAKEDIR} COMPONENT wbe_development)

if(TARGET wbe)
  install(TARGETS wbe RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT wbe_runtime)
endif()

# Static libraries carry their private link dependencies ($<LINK_ONLY:...>) into the export;
# wbeConfig.cmake finds them again. The flag tells it whether it must.
get_target_property(_wbe_core_type wbe_core TYPE)
if(_wbe_core_type STREQUAL "STATIC_LIBRARY")
  set(WBE_STATIC_LIBS ON)
else()
  set(WBE_STATIC_LIBS OFF)
endif()

configure_package_config_file(
  ${PROJECT_SOURCE_DIR}/cmake/wbeConfig.cmake.in
  ${PROJECT_BINARY_DIR}/wbeConfig.cmake
  INSTALL_DESTINATION ${WBE_INSTALL_CMAKEDIR}
  NO_SET_AND_CHECK_MACRO)
write_basic_package_version_file(
  ${PROJECT_BINARY_DIR}/wbeConfigVersion.cmake
  VERSION ${PROJECT_VERSION}
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/wbeConfig.cmake ${PROJECT_BINARY_DIR}/wbeConfigVersion.cmake
        DESTINATION ${WBE_INSTALL_CMAKEDIR} COMPONENT wbe_development)
