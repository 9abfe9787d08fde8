# wbe_service: the code behind the `wbe` program, shared with tests/service. Each subcommand is one
# source file here (see commands.hpp); add new ones to this list.
add_library(wbe_service
  model_info.cpp
  model_loading.cpp
  table.cpp
  config.cpp
  serve_config.cpp
  offset_tracking_config.cpp
  signals.cpp
  replay.cpp
  replay_command.cpp
  replay_input.cpp
  replay_output.cpp
  replay_offsets.cpp
  localisation_setup.cpp
  sim_command.cpp
  experiment.cpp
  experiment_identify.cpp
  experiment_impedance.cpp
  experiment_rig.cpp
  plant_estimation.cpp
  experiment_analysis.cpp
  experiment_command.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/embedded_config.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/embedded_motors.cpp)
add_library(wbe::service ALIAS wbe_service)
target_include_directories(wbe_service PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/..>)
target_link_libraries(wbe_service
  PUBLIC wbe::core wbe::resolver wbe::yaml CLI11::CLI11 nlohmann_json::nlohmann_json
  PRIVATE wbe::warnings OpenMP::OpenMP_CXX wbe::sim)

# config/icub.yaml compiled into the binary (service/config.hpp: EmbeddedDefaultConfigText).
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/embedded_config.cpp
  COMMAND ${CMAKE_COMMAND} -DINPUT=${PROJECT_SOURCE_DIR}/config/icub.yaml
          -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/embedded_config.cpp
          -P ${CMAKE_CURRENT_SOURCE_DIR}/config_embed.cmake
  DEPENDS ${PROJECT_SOURCE_DIR}/config/icub.yaml ${CMAKE_CURRENT_SOURCE_DIR}/config_embed.cmake
  COMMENT "Embedding config/icub.yaml")
# config/motors.yaml too: the embedded icub.yaml's controller.motors (EmbeddedMotorsText).
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/embedded_motors.cpp
  COMMAND ${CMAKE_COMMAND} -DINPUT=${PROJECT_SOURCE_DIR}/config/motors.yaml
          -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/embedded_motors.cpp -DFUNCTION=EmbeddedMotorsText
          -P ${CMAKE_CURRENT_SOURCE_DIR}/config_embed.cmake
  DEPENDS ${PROJECT_SOURCE_DIR}/config/motors.yaml ${CMAKE_CURRENT_SOURCE_DIR}/config_embed.cmake
  COMMENT "Embedding config/motors.yaml")

add_executable(wbe main.cpp)
target_link_libraries(wbe PRIVATE wbe::service wbe::warnings)

# The DDS service (docs/dds.md): the C++ layer over Cyclone's C API, conversions, `wbe serve`,
# `wbe echo` and `wbe sim --dds`.
target_sources(wbe_service PRIVATE
  dds/dds.cpp
  dds/security.cpp
  dds/messages.cpp
  dds/serve.cpp
  dds/serve_commands.cpp
  dds/command_parser.cpp
  dds/serve_inputs.cpp
  dds/serve_offsets.cpp
  dds/serve_outputs.cpp
  dds/serve_estimate.cpp
  dds/serve_status.cpp
  dds/serve_diagnostics.cpp
  plant_link.cpp
  controller_setup.cpp
  serve_command.cpp
  realtime.cpp
  echo_command.cpp
  sim_dds.cpp
  experiment_dds.cpp)
target_link_libraries(wbe_service PUBLIC wbe::idl)

# DDS Security (docs/security.md): the files are checked with OpenSSL before Cyclone loads its
# builtin plugins, which Debian installs in a private directory beside libddsc.
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
target_link_libraries(wbe_service PRIVATE OpenSSL::Crypto)
find_path(WBE_DDS_SECURITY_PLUGIN_DIR libdds_security_auth.so
  PATHS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/libddsc0debian /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}
        /usr/local/lib NO_DEFAULT_PATH)
if(WBE_DDS_SECURITY_PLUGIN_DIR)
  set_property(SOURCE dds/security.cpp APPEND PROPERTY COMPILE_DEFINITIONS
    WBE_DDS_SECURITY_PLUGIN_DIR="${WBE_DDS_SECURITY_PLUGIN_DIR}")
endif()

# wbe experiment: finds config/actuators.yaml and scripts/plot_experiment.py in the source tree
# when the working directory does not hold them.
set_source_files_properties(experiment.cpp PROPERTIES
  COMPILE_DEFINITIONS WBE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The replay's JSON reader (service/replay_json_fast.hpp): simdjson's DOM parser (Debian's
# libsimdjson-dev).
target_link_libraries(wbe_service PRIVATE simdjson::simdjson)
# MCAP record and replay (docs/recording.md): the container (Debian's zstd, lz4 and zlib for
# compression and CRCs) and the ROS 2 messages' CDR and schemas.
find_package(PkgConfig REQUIRED)
pkg_check_modules(WBE_ZSTD REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(WBE_LZ4 REQUIRED IMPORTED_TARGET liblz4)
find_package(ZLIB REQUIRED)
target_sources(wbe_service PRIVATE
  mcap/mcap_writer.cpp
  mcap/mcap_reader.cpp
  mcap/ros2_messages.cpp
  mcap/recorder.cpp
  record_command.cpp
  replay_mcap.cpp)
target_link_libraries(wbe_service PRIVATE PkgConfig::WBE_ZSTD PkgConfig::WBE_LZ4 ZLIB::ZLIB)
