# core_test: the GoogleTest suite of wbe::core, one binary (fixtures under fixtures/).
file(GLOB core_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(core_test ${core_test_sources})
target_link_libraries(core_test PRIVATE wbe::core wbe::warnings GTest::gtest_main
                                        PkgConfig::TINYXML)
target_compile_definitions(core_test PRIVATE
  WBE_TEST_FIXTURES="${CMAKE_CURRENT_SOURCE_DIR}/fixtures")

# alloc_test.cpp counts heap allocations. operator new/delete are replaced in the binary, which
# catches every std:: container; Eigen allocates with malloc directly, so the malloc family is
# also wrapped at link time. --wrap only reaches objects linked statically into core_test, so it
# needs wbe_core to be a static library.
get_target_property(wbe_core_type wbe_core TYPE)
if(wbe_core_type STREQUAL "STATIC_LIBRARY")
  target_link_options(core_test PRIVATE
    "LINKER:--wrap=malloc,--wrap=calloc,--wrap=realloc,--wrap=free"
    "LINKER:--wrap=aligned_alloc,--wrap=posix_memalign,--wrap=memalign")
  target_compile_definitions(core_test PRIVATE WBE_TEST_WRAP_MALLOC=1)
else()
  message(WARNING "wbe_core is not static: alloc_test sees operator new only, not Eigen's malloc")
endif()

gtest_discover_tests(core_test
  DISCOVERY_MODE PRE_TEST
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
  PROPERTIES TIMEOUT 60 LABELS core)
