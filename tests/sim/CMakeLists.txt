# sim_test: the GoogleTest suite of wbe::sim (the Bullet plant, actuators, sensors, scenarios).
file(GLOB sim_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(sim_test ${sim_test_sources})
target_link_libraries(sim_test PRIVATE wbe::sim wbe::resolver wbe::warnings GTest::gtest_main
                               nlohmann_json::nlohmann_json)
target_compile_definitions(sim_test PRIVATE
  WBE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  WBE_SIM_FIXTURES="${CMAKE_CURRENT_SOURCE_DIR}/fixtures"
  $<$<TARGET_EXISTS:wbe>:WBE_EXE="$<TARGET_FILE:wbe>">)
if(TARGET wbe)
  add_dependencies(sim_test wbe)
endif()
gtest_discover_tests(sim_test
  TEST_PREFIX "sim."
  DISCOVERY_MODE PRE_TEST
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
  PROPERTIES TIMEOUT 120 LABELS sim)

