# wbe_sim: the Bullet iCub plant, actuators, sensors and scenarios (see docs/sim.md).
# Depends on wbe::core, Bullet (double precision) and wbe::yaml (the strict reader of the scenario
# and actuator files and the shared motor description).
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet-float64)

add_library(wbe_sim
  src/actuators.cpp
  src/meshes.cpp
  src/plant.cpp
  src/scenario.cpp
  src/sensors.cpp
  src/simulation.cpp)
add_library(wbe::sim ALIAS wbe_sim)
target_include_directories(wbe_sim PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(wbe_sim
  PUBLIC wbe::core wbe::yaml
  PRIVATE wbe::warnings PkgConfig::BULLET urdfdom::urdfdom_model)
# Bullet's headers are not ours to warn about.
get_target_property(_wbe_bullet_includes PkgConfig::BULLET INTERFACE_INCLUDE_DIRECTORIES)
target_include_directories(wbe_sim SYSTEM PRIVATE ${_wbe_bullet_includes})
