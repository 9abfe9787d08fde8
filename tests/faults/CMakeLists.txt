# Fault injection (issue 15, item 4; docs/late_samples.md): the short fault tests, in ctest.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
set(WBE_FAULTS_ENV
    "CYCLONEDDS_URI=file://${PROJECT_SOURCE_DIR}/config/cyclonedds-loopback.xml"
    "PYTHONPATH=${PROJECT_SOURCE_DIR}/.deps/python")

# kill -9 the plant mid-run: setpoints zero within the deadline, status says why; a new run's
# estimates valid within 2 periods (domain 203).
add_test(NAME faults.plant_kill
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/plant_kill_test.py
          $<TARGET_FILE:wbe> ${PROJECT_SOURCE_DIR} 203)
set_tests_properties(faults.plant_kill PROPERTIES
  ENVIRONMENT "${WBE_FAULTS_ENV}" TIMEOUT 600 LABELS faults)
