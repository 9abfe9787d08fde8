# Fault injection (issue 15 item 4; docs/faults.md), loopback only, each test its own domain.
# Subscriber faults (domain 215), the short soak (216), kill -9 of the plant (203; hold, ramp and
# zero: docs/late_samples.md).
add_executable(wbe_fault_subscriber fault_subscriber.cpp)
target_link_libraries(wbe_fault_subscriber PRIVATE wbe::service wbe::warnings)
target_include_directories(wbe_fault_subscriber PRIVATE ${PROJECT_SOURCE_DIR})

find_package(Python3 REQUIRED COMPONENTS Interpreter)
set(WBE_FAULTS_LOOPBACK
  "CYCLONEDDS_URI=file://${PROJECT_SOURCE_DIR}/config/cyclonedds-loopback.xml")
# Real-time criteria that a sanitizer build cannot meet (ASan's quarantine grows RSS; its plant
# trails by several periods) are reported or relaxed there, and asserted in dev and release.
if(WBE_SANITIZE)
  list(APPEND WBE_FAULTS_LOOPBACK "WBE_SANITIZED=1")
endif()
if(WBE_BUILD_BENCHMARKS)
  add_test(NAME faults.subscribers
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/subscriber_faults_test.py
            $<TARGET_FILE:wbe_bench_dds_latency> $<TARGET_FILE:wbe>
            $<TARGET_FILE:wbe_fault_subscriber> 215 --rounds 1 --seconds 5 --rate 100 --retries 2
            --phases baseline,never,never_all,ten_viewers)
  set_tests_properties(faults.subscribers PROPERTIES
    ENVIRONMENT "${WBE_FAULTS_LOOPBACK}" TIMEOUT 400 LABELS "dds;faults")
endif()

# The soak's short version (scripts/soak.sh; the 30-minute run's figures are in docs/faults.md):
# 30 s of serve and sim in real time: RSS growth <= 1 MB, nothing dropped, no estimator error;
# the lost samples are reported, not asserted (a shared VM stalls; docs/faults.md).
add_test(NAME faults.soak_short
  COMMAND ${PROJECT_SOURCE_DIR}/scripts/soak.sh --seconds 30 --domain 216
          --wbe $<TARGET_FILE:wbe> --out ${CMAKE_CURRENT_BINARY_DIR}/soak_short --report-loss)
set_tests_properties(faults.soak_short PROPERTIES
  ENVIRONMENT "${WBE_FAULTS_LOOPBACK}" TIMEOUT 300 LABELS "dds;faults")
set(WBE_FAULTS_ENV ${WBE_FAULTS_LOOPBACK} "PYTHONPATH=${PROJECT_SOURCE_DIR}/.deps/python")

# kill -9 the plant mid-run: setpoints zero within the deadline, status says why; a new run's
# estimates valid within 2 periods (domain 203).
add_test(NAME faults.plant_kill
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/plant_kill_test.py
          $<TARGET_FILE:wbe> ${PROJECT_SOURCE_DIR} 203)
# Alone: beside another real-time test the new run's first F/T and IMU samples can trail its
# first joint state by more than 2 periods (measured 4 ms in a dev build), which is the race
# docs/faults.md describes, not what this test is for.
set_tests_properties(faults.plant_kill PROPERTIES
  ENVIRONMENT "${WBE_FAULTS_ENV}" TIMEOUT 600 LABELS faults RUN_SERIAL TRUE)
