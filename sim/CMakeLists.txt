# wbe_sim: the Bullet iCub plant, actuators, sensors and scenarios (see docs/sim.md).
# Depends on wbe::core, Bullet (double precision) and wbe::yaml (the strict reader of the scenario
# and actuator files and the shared motor description); found by the top-level CMakeLists.txt.

add_library(wbe_sim
  src/actuators.cpp
  src/meshes.cpp
  src/plant.cpp
  src/scenario.cpp
  src/sensors.cpp
  src/simulation.cpp)
add_library(wbe::sim ALIAS wbe_sim)
set_target_properties(wbe_sim PROPERTIES EXPORT_NAME sim)
# The public headers include no Bullet or yaml-cpp header (the plant hides Bullet behind a
# pointer), so both stay PRIVATE; a static wbe::sim still needs them at link time, which the
# installed wbeConfig.cmake finds again.
target_include_directories(wbe_sim PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(wbe_sim
  PUBLIC wbe::core wbe::yaml
  PRIVATE $<BUILD_INTERFACE:wbe::warnings> PkgConfig::BULLET urdfdom::urdfdom_model)
# Bullet's headers are not ours to warn about.
get_target_property(_wbe_bullet_includes PkgConfig::BULLET INTERFACE_INCLUDE_DIRECTORIES)
target_include_directories(wbe_sim SYSTEM PRIVATE ${_wbe_bullet_includes})
