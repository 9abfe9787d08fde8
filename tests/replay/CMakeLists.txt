# replay_test: the strict YAML configuration and `wbe replay` (in-process and the built `wbe`).
# replay_generate: synthetic, physically consistent replay input with known answers.
add_library(wbe_replay_synthetic STATIC synthetic.cpp)
target_include_directories(wbe_replay_synthetic PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(wbe_replay_synthetic PUBLIC wbe::core PRIVATE wbe::warnings)

add_executable(replay_generate generate_samples.cpp)
target_link_libraries(replay_generate PRIVATE wbe_replay_synthetic wbe::resolver CLI11::CLI11
                                              wbe::warnings)

add_executable(replay_test
  config_test.cpp
  json_reader_test.cpp
  json_fast_reader_test.cpp
  replay_output_test.cpp
  replay_test.cpp
  offset_tracking_config_test.cpp)
target_link_libraries(replay_test PRIVATE
  wbe::service wbe_replay_synthetic wbe::warnings GTest::gtest_main simdjson::simdjson)
target_compile_definitions(replay_test PRIVATE
  WBE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  WBE_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
gtest_discover_tests(replay_test TEST_PREFIX "replay." DISCOVERY_MODE PRE_TEST
                     DISCOVERY_TIMEOUT 60)

# The built program end to end (a Python script, a client independent of the C++ code):
# generate a consistent log, replay it with `wbe`, compare; then a malformed line via stdin.
find_program(WBE_PYTHON3 python3)
if(WBE_PYTHON3)
  add_test(NAME replay.cli_end_to_end
    COMMAND ${WBE_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/cli_end_to_end.py
      --generate $<TARGET_FILE:replay_generate> --wbe $<TARGET_FILE:wbe>
      --work-dir ${CMAKE_CURRENT_BINARY_DIR}/cli_end_to_end)
else()
  message(WARNING "python3 not found: replay.cli_end_to_end is not run")
endif()

# The simdjson reader against the hand-written reference, whole program: every log kind
# (synthetic, holed, saturated, bad lines, a plant log) must give byte-identical output and
# stderr with WBE_REPLAY_JSON=reference and without (compare_replay_outputs.py).
if(WBE_PYTHON3)
  add_test(NAME replay.outputs_byte_identical
    COMMAND ${WBE_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/compare_replay_outputs.py
      --old $<TARGET_FILE:wbe> --old-env WBE_REPLAY_JSON=reference --new $<TARGET_FILE:wbe>
      --generate $<TARGET_FILE:replay_generate>
      --arm-urdf ${CMAKE_CURRENT_SOURCE_DIR}/data/two_sensor_arm.urdf
      --scenario ${PROJECT_SOURCE_DIR}/config/scenarios/static_pose.yaml
      --config ${PROJECT_SOURCE_DIR}/config/icub.yaml
      --work-dir ${CMAKE_CURRENT_BINARY_DIR}/outputs_byte_identical)
endif()
