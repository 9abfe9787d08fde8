# estimator_test: the GoogleTest suite of the whole-body estimator (core/src/estimator.cpp).
file(GLOB estimator_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(estimator_test ${estimator_test_sources})
# alloc_test.cpp counts heap allocations around the per-sample calls with the shared counter
# (tests/common/heap_counter.hpp: operator new/delete replaced, the malloc family wrapped).
target_link_libraries(estimator_test PRIVATE wbe::core wbe::resolver wbe::warnings
                                             wbe::test_heap_counter wbe::test_icub_limbs
                                             GTest::gmock GTest::gtest_main)

gtest_discover_tests(estimator_test
  DISCOVERY_MODE PRE_TEST
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
  PROPERTIES TIMEOUT 120 LABELS estimator)
