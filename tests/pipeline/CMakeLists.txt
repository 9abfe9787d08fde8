# One estimation cycle for every front end (docs/estimator.md, "The estimation cycle"): the
# same plant run through `wbe replay`, `wbe serve` over DDS (domain 150) and the experiment
# rig's in-process front end must give the same estimates.
add_executable(pipeline_rig_estimates rig_estimates.cpp)
target_link_libraries(pipeline_rig_estimates PRIVATE wbe::service wbe::sim wbe::warnings)
target_include_directories(pipeline_rig_estimates PRIVATE ${PROJECT_SOURCE_DIR})

find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME pipeline.front_ends
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/front_ends_test.py
          $<TARGET_FILE:wbe> $<TARGET_FILE:pipeline_rig_estimates> ${PROJECT_SOURCE_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/front_ends 150)
set_tests_properties(pipeline.front_ends PROPERTIES
  ENVIRONMENT "CYCLONEDDS_URI=file://${PROJECT_SOURCE_DIR}/config/cyclonedds-loopback.xml;PYTHONPATH=${PROJECT_SOURCE_DIR}/.deps/python"
  TIMEOUT 600 LABELS pipeline)
