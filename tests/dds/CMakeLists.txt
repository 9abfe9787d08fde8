# dds_test: the IDL round trip, the conversions and the DDS service (loopback only; every test
# has its own domain id, 10..59; control_modes_test 120..139; serve_estimate_test 170..179;
# diagnostics_test 226..229; offsets_serve_test 160, serve_offsets_test 161..164). The Python
# client test (40) runs docs/examples with the PyPI
# cyclonedds package from .deps/python (scripts/setup.sh).
add_executable(dds_test
  cli_test.cpp
  diagnostics_test.cpp
  idl_roundtrip_test.cpp
  messages_test.cpp
  serve_test.cpp
  serve_estimate_test.cpp
  serve_offsets_test.cpp
  control_modes_test.cpp
  ${PROJECT_SOURCE_DIR}/tests/service/test_util.cpp)
target_link_libraries(dds_test PRIVATE wbe::service wbe::sim wbe::warnings
  wbe::test_heap_counter GTest::gtest_main)
target_include_directories(dds_test PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(dds_test PRIVATE
  WBE_EXE="$<TARGET_FILE:wbe>"
  WBE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(dds_test wbe)
set(WBE_DDS_LOOPBACK "CYCLONEDDS_URI=file://${PROJECT_SOURCE_DIR}/config/cyclonedds-loopback.xml")
gtest_discover_tests(dds_test TEST_PREFIX "dds." DISCOVERY_TIMEOUT 60
  PROPERTIES ENVIRONMENT "${WBE_DDS_LOOPBACK}" TIMEOUT 120)

find_package(Python3 REQUIRED COMPONENTS Interpreter)
# A Python test of the built wbe, run as SCRIPT WBE SOURCE_DIR DOMAIN on loopback DDS with the
# Python DDS client (.deps/python, and the MCAP readers' .deps/python-mcap with MCAP) on its path.
function(wbe_dds_python_test name script domain)
  cmake_parse_arguments(ARG "MCAP" "TIMEOUT" "LABELS" ${ARGN})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 300)
  endif()
  set(path "${PROJECT_SOURCE_DIR}/.deps/python")
  if(ARG_MCAP)
    string(APPEND path ":${PROJECT_SOURCE_DIR}/.deps/python-mcap")
  endif()
  add_test(NAME ${name}
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/${script}
            $<TARGET_FILE:wbe> ${PROJECT_SOURCE_DIR} ${domain})
  set_tests_properties(${name} PROPERTIES
    ENVIRONMENT "${WBE_DDS_LOOPBACK};PYTHONPATH=${path}" TIMEOUT ${ARG_TIMEOUT})
  if(ARG_LABELS)
    set_tests_properties(${name} PROPERTIES LABELS "${ARG_LABELS}")
  endif()
endfunction()

# The independent client: docs/examples/left_arm_tau_e.py against `wbe serve` fed by
# `wbe sim --dds --lockstep` (domain 40), plus `wbe echo`.
wbe_dds_python_test(dds.python_client python_client_test.py 40)

# The diagnostics type both ways through the Python client (domain 225).
wbe_dds_python_test(dds.diagnostics_python diagnostics_python_test.py 225)

# Online F/T offset tracking in `wbe serve` (issue 13; issue 15's kill -9 restart; domain 160):
# convergence on a short offsets_hanging in lock-step, the offsets saved on SIGINT and by
# save_offsets and back after a restart and after kill -9, freeze/reset, a bad offsets file.
wbe_dds_python_test(dds.offsets_serve offsets_serve_test.py 160 TIMEOUT 600 LABELS dds offsets)

# The located contact over DDS (issue 12): a forearm poke from `wbe sim --dds --lockstep`, the
# located point and wrench read by a Python subscriber (domain 165), the live view beside it,
# and the run recorded by `wbe serve --record` decoded by mcap and rosbags (independent readers).
wbe_dds_python_test(dds.located_contact located_test.py 165 MCAP)

# `wbe experiment --dds` against `wbe serve` (domain 41): identify_elbow and a short stiffness
# run and torque_tracking, each compared with the paper's target and with the same run in-process.
add_test(NAME dds.experiment_over_dds
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/experiment_dds_test.py
          $<TARGET_FILE:wbe> 41)
set_tests_properties(dds.experiment_over_dds PROPERTIES
  ENVIRONMENT "${WBE_DDS_LOOPBACK}" TIMEOUT 900 LABELS control)

# scripts/run.sh stops within 2 s, each wbe on SIGINT with its summary, nothing orphaned
# (issue 17): Ctrl-C (SIGINT to its process group; domain 201) and the view exiting first (202).
foreach(mode_domain "sigint;201" "view_exits;202")
  list(GET mode_domain 0 mode)
  list(GET mode_domain 1 domain)
  add_test(NAME demo.stop_${mode}
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/demo_stop_test.py
            ${PROJECT_SOURCE_DIR}/scripts/run.sh $<TARGET_FILE:wbe> ${domain} ${mode})
  set_tests_properties(demo.stop_${mode} PROPERTIES TIMEOUT 300 LABELS "demo;dds")
endforeach()
