# Helpers shared by the test binaries (tests/common: the heap-allocation counter).
add_subdirectory(common)

# One GoogleTest binary per module; each module's directory adds its own. The modules that need
# wbe::sim or the service are skipped when those are not built.
set(wbe_test_modules core estimator)
if(WBE_BUILD_SIM)
  list(APPEND wbe_test_modules sim)
endif()
if(WBE_BUILD_SERVICE)
  list(APPEND wbe_test_modules replay service control dds scenarios pipeline security faults
       mcap localisation)
endif()
if(WBE_BUILD_SERVICE AND WBE_BUILD_SIM)
  list(APPEND wbe_test_modules offsets)  # wbe sim -> wbe replay --track-offsets
endif()
foreach(module ${wbe_test_modules})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()

# A consumer project built against `cmake --install` output (tests/install).
add_subdirectory(install)
