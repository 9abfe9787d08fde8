# Helpers shared by the test binaries (tests/common: the heap-allocation counter).
add_subdirectory(common)

# One GoogleTest binary per module; each module's directory adds its own.
foreach(module core estimator replay sim service control dds scenarios pipeline)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
