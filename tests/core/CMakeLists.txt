# core_test: the GoogleTest suite of wbe::core, one binary (fixtures under fixtures/).
file(GLOB core_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(core_test ${core_test_sources})
target_link_libraries(core_test PRIVATE wbe::core wbe::resolver wbe::warnings GTest::gtest_main
                                        PkgConfig::TINYXML)
target_compile_definitions(core_test PRIVATE
  WBE_TEST_FIXTURES="${CMAKE_CURRENT_SOURCE_DIR}/fixtures")

# alloc_test.cpp counts heap allocations with the shared counter (tests/common).
target_link_libraries(core_test PRIVATE wbe::test_heap_counter)

gtest_discover_tests(core_test
  DISCOVERY_MODE PRE_TEST
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
  PROPERTIES TIMEOUT 60 LABELS core)
