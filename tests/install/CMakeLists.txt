# install.consumer: `cmake --install` this build into a scratch prefix, then configure, build and
# run the consumer project (consumer/) against it with find_package(wbe), with this build's
# generator, compilers, build type and sanitizer flags (an ASan-built static wbe::core only links
# into ASan code). The URDF is iCubGenova04 from the project-local icub-models (scripts/setup.sh);
# without it the consumer is still built and the test reports itself skipped.
set(WBE_INSTALL_TEST_URDF
    "${PROJECT_SOURCE_DIR}/.deps/icub-models/share/iCub/robots/iCubGenova04/model.urdf")

set(_wbe_consumer_cxx_flags "${CMAKE_CXX_FLAGS}")
set(_wbe_consumer_link_flags "${CMAKE_EXE_LINKER_FLAGS}")
if(WBE_SANITIZE)
  # The same flags as the top-level add_compile_options/add_link_options.
  string(APPEND _wbe_consumer_cxx_flags
         " -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all")
  string(APPEND _wbe_consumer_link_flags " -fsanitize=address,undefined")
endif()
string(TOUPPER "${CMAKE_BUILD_TYPE}" _wbe_build_type_upper)
if(WBE_BUILD_SIM)
  set(_wbe_consumer_sim ON)
else()
  set(_wbe_consumer_sim OFF)
endif()

add_test(NAME install.consumer
  COMMAND ${CMAKE_COMMAND}
    -DWBE_BUILD_DIR=${PROJECT_BINARY_DIR}
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/work
    -DCONSUMER_SOURCE=${CMAKE_CURRENT_SOURCE_DIR}/consumer
    -DURDF=${WBE_INSTALL_TEST_URDF}
    -DGENERATOR=${CMAKE_GENERATOR}
    -DMAKE_PROGRAM=${CMAKE_MAKE_PROGRAM}
    -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
    -DCXX_LAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER}
    -DBUILD_TYPE=${CMAKE_BUILD_TYPE}
    "-DCXX_FLAGS=${_wbe_consumer_cxx_flags}"
    "-DCXX_FLAGS_CONFIG=${CMAKE_CXX_FLAGS_${_wbe_build_type_upper}}"
    "-DLINK_FLAGS=${_wbe_consumer_link_flags}"
    -DWITH_SIM=${_wbe_consumer_sim}
    -DWERROR=${WBE_WERROR}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/run_consumer_test.cmake)
set_tests_properties(install.consumer PROPERTIES
  LABELS install TIMEOUT 900 SKIP_REGULAR_EXPRESSION "install.consumer: SKIPPED"
  # Shares nothing with other tests but the finished build; the prefix is its own.
  RESOURCE_LOCK wbe_install_work)
