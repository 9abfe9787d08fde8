# Driver of the ctest test install.consumer (see CMakeLists.txt here); run with cmake -P:
#   1. cmake --install <WBE_BUILD_DIR> --component wbe_development --prefix <WORK_DIR>/prefix
#   2. configure consumer/ with -DCMAKE_PREFIX_PATH=<WORK_DIR>/prefix (same generator, compiler,
#      build type and flags as the wbe build), build it;
#   3. run wbe_consumer <URDF> (and wbe_consumer_sim when WITH_SIM), or print SKIPPED (ctest's
#      SKIP_REGULAR_EXPRESSION) when the URDF is not installed.
cmake_minimum_required(VERSION 3.25)

foreach(var WBE_BUILD_DIR WORK_DIR CONSUMER_SOURCE URDF GENERATOR CXX_COMPILER)
  if(NOT DEFINED ${var} OR "${${var}}" STREQUAL "")
    message(FATAL_ERROR "run_consumer_test.cmake: -D${var}=... is required")
  endif()
endforeach()

function(run step)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "install.consumer: ${step} failed (exit ${rc}):\n  ${ARGN}")
  endif()
endfunction()

set(prefix "${WORK_DIR}/prefix")
set(consumer_build "${WORK_DIR}/consumer")
file(REMOVE_RECURSE "${WORK_DIR}")

message(STATUS "install.consumer: installing ${WBE_BUILD_DIR} into ${prefix}")
run("cmake --install" ${CMAKE_COMMAND} --install "${WBE_BUILD_DIR}" --prefix "${prefix}"
    --component wbe_development)

# What a consumer gets must not include a private header of core or sim (wbe::yaml comes
# with sim: its public headers name wbe::yaml's ConfigError).
file(GLOB_RECURSE installed_headers RELATIVE "${prefix}/include" "${prefix}/include/*")
foreach(header IN LISTS installed_headers)
  if(NOT header MATCHES "^wbe/(core|sim|yaml)/[a-z_]+\\.hpp$")
    message(FATAL_ERROR "install.consumer: unexpected installed header include/${header}")
  endif()
  file(STRINGS "${prefix}/include/${header}" includes REGEX "^#include \"")
  foreach(line IN LISTS includes)
    string(REGEX REPLACE "^#include \"([^\"]+)\".*" "\\1" included "${line}")
    if(NOT EXISTS "${prefix}/include/${included}")
      message(FATAL_ERROR "install.consumer: include/${header} includes \"${included}\", "
                          "which is not installed")
    endif()
  endforeach()
endforeach()

set(configure_args
  -S "${CONSUMER_SOURCE}" -B "${consumer_build}" -G "${GENERATOR}"
  "-DCMAKE_PREFIX_PATH=${prefix}"
  "-DCMAKE_CXX_COMPILER=${CXX_COMPILER}"
  "-DCMAKE_BUILD_TYPE=${BUILD_TYPE}"
  "-DCMAKE_CXX_FLAGS=${CXX_FLAGS}"
  "-DCMAKE_EXE_LINKER_FLAGS=${LINK_FLAGS}"
  "-DWBE_CONSUMER_SIM=${WITH_SIM}"
  "-DWBE_CONSUMER_WERROR=${WERROR}"
  # Only the installed package: never this build tree or a user package registry.
  -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF)
if(MAKE_PROGRAM)
  list(APPEND configure_args "-DCMAKE_MAKE_PROGRAM=${MAKE_PROGRAM}")
endif()
if(CXX_LAUNCHER)
  list(APPEND configure_args "-DCMAKE_CXX_COMPILER_LAUNCHER=${CXX_LAUNCHER}")
endif()
if(BUILD_TYPE)
  string(TOUPPER "${BUILD_TYPE}" config)
  list(APPEND configure_args "-DCMAKE_CXX_FLAGS_${config}=${CXX_FLAGS_CONFIG}")
endif()
run("configuring the consumer" ${CMAKE_COMMAND} ${configure_args})
run("building the consumer" ${CMAKE_COMMAND} --build "${consumer_build}")

if(NOT EXISTS "${URDF}")
  message("install.consumer: SKIPPED running the consumer: ${URDF} is not there "
          "(scripts/setup.sh installs icub-models); it was installed against and built")
  return()
endif()
run("wbe_consumer" "${consumer_build}/wbe_consumer" "${URDF}")
if(WITH_SIM)
  run("wbe_consumer_sim" "${consumer_build}/wbe_consumer_sim" "${URDF}")
endif()
message(STATUS "install.consumer: passed")
