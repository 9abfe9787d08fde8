# Helpers shared by the test binaries.
#
# wbe_test_heap_counter (heap_counter.hpp): counting operator new/delete and, when wbe_core is a
# static library, the malloc family wrapped at link time (Eigen allocates with malloc; --wrap
# reaches only objects linked statically into the test). Link it into a test binary with
# target_link_libraries(<test> PRIVATE wbe::test_heap_counter).
add_library(wbe_test_heap_counter OBJECT heap_counter.cpp)
add_library(wbe::test_heap_counter ALIAS wbe_test_heap_counter)
target_include_directories(wbe_test_heap_counter PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(wbe_test_heap_counter PRIVATE wbe::warnings)
get_target_property(wbe_core_type_for_heap_counter wbe_core TYPE)
if(wbe_core_type_for_heap_counter STREQUAL "STATIC_LIBRARY")
  target_link_options(wbe_test_heap_counter INTERFACE
    "LINKER:--wrap=malloc,--wrap=calloc,--wrap=realloc,--wrap=free"
    "LINKER:--wrap=aligned_alloc,--wrap=posix_memalign,--wrap=memalign")
  target_compile_definitions(wbe_test_heap_counter PUBLIC WBE_TEST_WRAP_MALLOC=1)
else()
  message(WARNING "wbe_core is not static: the heap counter sees operator new only, not "
                  "Eigen's malloc")
endif()

# wbe_test_icub_limbs (icub_limbs.hpp): the iCub's limbs read from config/icub.yaml.
add_library(wbe_test_icub_limbs STATIC icub_limbs.cpp)
add_library(wbe::test_icub_limbs ALIAS wbe_test_icub_limbs)
target_include_directories(wbe_test_icub_limbs PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(wbe_test_icub_limbs PUBLIC wbe::core PRIVATE wbe::yaml wbe::warnings)
target_compile_definitions(wbe_test_icub_limbs PRIVATE WBE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
