# The scenario suite (docs/scenarios.md): one ctest per spec in specs/, each `wbe sim --dds
# --lockstep` and `wbe serve` as two processes on a private loopback domain (80 + index),
# checked against the plant's truth; then a table of every scenario's metrics. Adding a
# scenario is adding a spec file (re-run cmake).
find_package(Python3 REQUIRED COMPONENTS Interpreter)
file(GLOB WBE_SCENARIO_SPECS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/specs/*.yaml)
list(SORT WBE_SCENARIO_SPECS)
set(WBE_SCENARIO_RESULTS ${CMAKE_CURRENT_BINARY_DIR}/results)
set(WBE_SCENARIO_ENV
  "CYCLONEDDS_URI=file://${PROJECT_SOURCE_DIR}/config/cyclonedds-loopback.xml"
  "PYTHONPATH=${PROJECT_SOURCE_DIR}/.deps/python")
set(domain 80)
set(scenario_tests)
foreach(spec ${WBE_SCENARIO_SPECS})
  get_filename_component(name ${spec} NAME_WE)
  add_test(NAME scenario.${name}
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/suite.py run ${spec}
            --wbe $<TARGET_FILE:wbe> --source ${PROJECT_SOURCE_DIR} --domain ${domain}
            --results ${WBE_SCENARIO_RESULTS})
  set_tests_properties(scenario.${name} PROPERTIES ENVIRONMENT "${WBE_SCENARIO_ENV}"
    TIMEOUT 600 LABELS scenario)
  list(APPEND scenario_tests scenario.${name})
  math(EXPR domain "${domain} + 1")
endforeach()
add_test(NAME scenario.table
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/suite.py table
          --results ${WBE_SCENARIO_RESULTS} ${WBE_SCENARIO_SPECS})
set_tests_properties(scenario.table PROPERTIES DEPENDS "${scenario_tests}" LABELS scenario)
