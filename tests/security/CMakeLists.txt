# DDS Security end to end (docs/security.md; issue 15 item 1): scripts/make_pki.sh, a secured
# `wbe serve` fed by a secured `wbe sim --dds`, and wbe_security_client as an intruder (no
# identity), the viewer and the operator; `wbe echo` with the viewer identity. Domains 210-214.
add_executable(wbe_security_client security_client.cpp)
target_link_libraries(wbe_security_client PRIVATE wbe::service wbe::warnings)
target_include_directories(wbe_security_client PRIVATE ${PROJECT_SOURCE_DIR})

find_package(Python3 REQUIRED COMPONENTS Interpreter)
set(WBE_SEC_LOOPBACK "CYCLONEDDS_URI=file://${PROJECT_SOURCE_DIR}/config/cyclonedds-loopback.xml")
add_test(NAME security.end_to_end
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/security_test.py
          $<TARGET_FILE:wbe> $<TARGET_FILE:wbe_security_client> ${PROJECT_SOURCE_DIR} 210)
# A missing, expired or mismatched file is a startup error naming it (no DDS traffic; 211).
add_test(NAME security.bad_files
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/bad_files_test.py
          $<TARGET_FILE:wbe> ${PROJECT_SOURCE_DIR} 211)
set_tests_properties(security.end_to_end security.bad_files PROPERTIES
  ENVIRONMENT "${WBE_SEC_LOOPBACK}" TIMEOUT 300 LABELS "dds;security")
