# estimator_test: the GoogleTest suite of the whole-body estimator (core/src/estimator.cpp).
file(GLOB estimator_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(estimator_test ${estimator_test_sources})
target_link_libraries(estimator_test PRIVATE wbe::core wbe::warnings GTest::gmock GTest::gtest_main)

# alloc_test.cpp counts heap allocations around the per-sample calls: operator new/delete are
# replaced in the binary (every std:: container), and the malloc family is wrapped at link time
# (Eigen allocates with malloc). --wrap reaches only objects linked statically into the test, so
# it needs wbe_core to be a static library.
get_target_property(wbe_core_type_for_estimator wbe_core TYPE)
if(wbe_core_type_for_estimator STREQUAL "STATIC_LIBRARY")
  target_link_options(estimator_test PRIVATE
    "LINKER:--wrap=malloc,--wrap=calloc,--wrap=realloc,--wrap=free"
    "LINKER:--wrap=aligned_alloc,--wrap=posix_memalign,--wrap=memalign")
  target_compile_definitions(estimator_test PRIVATE WBE_TEST_WRAP_MALLOC=1)
else()
  message(WARNING "wbe_core is not static: estimator alloc test sees operator new only")
endif()

gtest_discover_tests(estimator_test
  DISCOVERY_MODE PRE_TEST
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
  PROPERTIES TIMEOUT 120 LABELS estimator)
