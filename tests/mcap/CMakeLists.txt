# mcap_test: the MCAP container and the ROS 2 messages' CDR (service/mcap, docs/recording.md).
add_executable(mcap_test
  mcap_container_test.cpp
  ros2_messages_test.cpp)
target_link_libraries(mcap_test PRIVATE wbe::service wbe::warnings GTest::gtest_main)
target_include_directories(mcap_test PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(mcap_test PRIVATE WBE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(mcap_test TEST_PREFIX "mcap." DISCOVERY_TIMEOUT 60)

# The built program with independent MCAP tools (.deps/python-mcap, scripts/setup.sh): a bag
# written by mcap-ros2-support replays as its JSONL does; wbe's MCAP read by mcap and rosbags.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME mcap.bag_replay
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/bag_replay_test.py
          $<TARGET_FILE:wbe> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/bag_replay)
set_tests_properties(mcap.bag_replay PROPERTIES
  ENVIRONMENT "PYTHONPATH=${PROJECT_SOURCE_DIR}/.deps/python-mcap" TIMEOUT 600)

# `wbe record` and `wbe serve --record` over DDS (loopback, domain 220), decoded by mcap,
# mcap-ros2-support and rosbags, against what `wbe echo` saw.
add_test(NAME mcap.record
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/record_test.py
          $<TARGET_FILE:wbe> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/record 220)
set(WBE_MCAP_DDS_ENV
  "CYCLONEDDS_URI=file://${PROJECT_SOURCE_DIR}/config/cyclonedds-loopback.xml"
  "PYTHONPATH=${PROJECT_SOURCE_DIR}/.deps/python-mcap")
set_tests_properties(mcap.record PROPERTIES
  ENVIRONMENT "${WBE_MCAP_DDS_ENV}" TIMEOUT 600 LABELS dds)
