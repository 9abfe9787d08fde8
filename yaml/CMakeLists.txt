# wbe_yaml: the one strict YAML reader of every configuration file (icub.yaml, motors.yaml,
# actuators.yaml, scenarios) and the loader of the shared motor description into core's structs
# (wbe/core/actuation.hpp). Neither sim nor service; depends on wbe::core and yaml-cpp.
# yaml-cpp is PUBLIC because strict_yaml.hpp (the reader the loaders in sim/ and service/ use)
# takes YAML::Node; config_error.hpp and motors.hpp include no yaml-cpp header.
add_library(wbe_yaml
  src/strict_yaml.cpp
  src/motors.cpp)
add_library(wbe::yaml ALIAS wbe_yaml)
set_target_properties(wbe_yaml PROPERTIES EXPORT_NAME yaml)
target_include_directories(wbe_yaml PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(wbe_yaml
  PUBLIC wbe::core yaml-cpp
  PRIVATE $<BUILD_INTERFACE:wbe::warnings>)
