# wbe_service: the code behind the `wbe` program, shared with tests/service. Each subcommand is one
# source file here (see commands.hpp); add new ones to this list.
add_library(wbe_service
  model_info.cpp
  model_loading.cpp
  table.cpp
  config.cpp
  signals.cpp
  replay.cpp
  replay_command.cpp
  replay_input.cpp
  replay_output.cpp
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
  dds/messages.cpp
  dds/serve.cpp
  dds/serve_commands.cpp
  dds/serve_inputs.cpp
  dds/serve_outputs.cpp
  dds/serve_status.cpp
  plant_link.cpp
  controller_setup.cpp
  serve_command.cpp
  echo_command.cpp
  sim_dds.cpp
  experiment_dds.cpp)
target_link_libraries(wbe_service PUBLIC wbe::idl)

# wbe experiment: finds config/actuators.yaml and scripts/plot_experiment.py in the source tree
# when the working directory does not hold them.
set_source_files_properties(experiment.cpp PROPERTIES
  COMPILE_DEFINITIONS WBE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
