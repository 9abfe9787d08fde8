# control_test: the controllers (core/control.hpp), their agreement with the plant's actuators,
# the experiments' analysis and short closed-loop experiment runs (service/experiment.hpp).
file(GLOB control_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(control_test ${control_test_sources})
target_link_libraries(control_test PRIVATE wbe::core wbe::sim wbe::service wbe::warnings
                                   wbe::test_heap_counter GTest::gtest_main nlohmann_json::nlohmann_json)
target_compile_definitions(control_test PRIVATE
  WBE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  $<$<TARGET_EXISTS:wbe>:WBE_EXE="$<TARGET_FILE:wbe>">)
if(TARGET wbe)
  add_dependencies(control_test wbe)
endif()
gtest_discover_tests(control_test
  TEST_PREFIX "control."
  DISCOVERY_MODE PRE_TEST
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
  PROPERTIES TIMEOUT 600 LABELS control)
