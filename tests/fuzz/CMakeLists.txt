# The libFuzzer targets (docs/fuzzing.md), built by the `fuzz` preset (clang-14,
# -fsanitize=fuzzer,address,undefined; WBE_BUILD_FUZZ=ON) from the parsers' own sources: core,
# yaml, the service's configuration, replay and DDS message parsers, the plant's YAML readers;
# no Bullet, no DDS participant. Each target runs 20 s under ctest (label `fuzz`) from its seed
# corpus tests/fuzz/corpus/<target>/; scripts/fuzz.sh SECONDS runs them longer.

# config/icub.yaml and config/motors.yaml embedded, as in service/CMakeLists.txt.
foreach(embed IN ITEMS "config;icub;EmbeddedDefaultConfigText" "motors;motors;EmbeddedMotorsText")
  list(GET embed 0 stem)
  list(GET embed 1 file)
  list(GET embed 2 function)
  add_custom_command(
    OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/embedded_${stem}.cpp
    COMMAND ${CMAKE_COMMAND} -DINPUT=${PROJECT_SOURCE_DIR}/config/${file}.yaml
            -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/embedded_${stem}.cpp -DFUNCTION=${function}
            -P ${PROJECT_SOURCE_DIR}/service/config_embed.cmake
    DEPENDS ${PROJECT_SOURCE_DIR}/config/${file}.yaml ${PROJECT_SOURCE_DIR}/service/config_embed.cmake)
endforeach()

add_library(wbe_fuzz_parsers STATIC
  ${PROJECT_SOURCE_DIR}/service/config.cpp
  ${PROJECT_SOURCE_DIR}/service/serve_config.cpp
  ${PROJECT_SOURCE_DIR}/service/offset_tracking_config.cpp
  ${PROJECT_SOURCE_DIR}/service/replay_input.cpp
  ${PROJECT_SOURCE_DIR}/service/dds/messages.cpp
  ${PROJECT_SOURCE_DIR}/service/dds/dds.cpp
  ${PROJECT_SOURCE_DIR}/service/dds/command_parser.cpp
  ${PROJECT_SOURCE_DIR}/service/controller_setup.cpp
  ${PROJECT_SOURCE_DIR}/sim/src/actuators.cpp
  ${PROJECT_SOURCE_DIR}/sim/src/scenario.cpp
  ${PROJECT_SOURCE_DIR}/sim/src/sensors.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/embedded_config.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/embedded_motors.cpp
  fuzz_util.cpp)
target_include_directories(wbe_fuzz_parsers PUBLIC
  ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/sim/include ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(wbe_fuzz_parsers PUBLIC wbe::core wbe::yaml wbe::resolver wbe::idl
                                              nlohmann_json::nlohmann_json simdjson::simdjson)

set(wbe_fuzz_targets urdf motors config actuators scenario replay_line dds_messages command)
foreach(target IN LISTS wbe_fuzz_targets)
  add_executable(fuzz_${target} ${target}_fuzz.cpp)
  target_link_libraries(fuzz_${target} PRIVATE wbe_fuzz_parsers)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  # libFuzzer writes what it finds into the first directory (in the build tree) and only reads
  # the seeds.
  set(work ${CMAKE_CURRENT_BINARY_DIR}/corpus/${target})
  file(MAKE_DIRECTORY ${work} ${CMAKE_CURRENT_BINARY_DIR}/artifacts)
  add_test(NAME fuzz.${target}
           COMMAND fuzz_${target} -max_total_time=20 -timeout=10 -rss_limit_mb=2048
                   -print_final_stats=1 -artifact_prefix=${CMAKE_CURRENT_BINARY_DIR}/artifacts/${target}-
                   ${work} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${target}
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(fuzz.${target} PROPERTIES LABELS fuzz TIMEOUT 120)
endforeach()
