# service_test: the robot-model resolver (resolver/), the text helpers, `wbe model-info`
# in-process, the stop signals (service/signals.hpp) and the built `wbe` program run as a child
# process.
add_executable(service_test
  resolver_test.cpp
  table_test.cpp
  model_info_test.cpp
  cli_test.cpp
  signals_test.cpp
  test_util.cpp)
target_link_libraries(service_test PRIVATE wbe::service wbe::warnings GTest::gtest_main)
target_compile_definitions(service_test PRIVATE
  WBE_EXE="$<TARGET_FILE:wbe>"
  WBE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(service_test wbe)
gtest_discover_tests(service_test TEST_PREFIX "service." DISCOVERY_TIMEOUT 60)
