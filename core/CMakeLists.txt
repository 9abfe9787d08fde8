# wbe_core: model, kinematics, dynamics, estimator, controllers. Eigen and urdfdom only; it loads
# a URDF from a path or a string and never searches for robots (that is resolver/, the
# applications'). Installed and exported as wbe::core (cmake/install.cmake).
add_library(wbe_core
  src/spatial.cpp
  src/urdf_loader.cpp
  src/model.cpp
  src/dynamics.cpp
  src/estimator.cpp
  src/contact_planning.cpp
  src/ft_preprocessing.cpp
  src/offset_calibration.cpp
  src/offset_innovation.cpp
  src/offset_tracking.cpp
  src/cycle.cpp
  src/control.cpp
  src/control_cycle.cpp
  src/setpoint_guard.cpp
  src/actuation.cpp
  src/control_setup.cpp
  src/wire_names.cpp
  src/stl.cpp
  src/urdf_collisions.cpp
  src/link_surfaces.cpp
  src/locator.cpp)
add_library(wbe::core ALIAS wbe_core)
set_target_properties(wbe_core PROPERTIES EXPORT_NAME core)
target_include_directories(wbe_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# wbe::warnings is build-only: it must not reach the installed export.
target_link_libraries(wbe_core
  PUBLIC Eigen3::Eigen
  PRIVATE $<BUILD_INTERFACE:wbe::warnings> urdfdom::urdfdom_model PkgConfig::TINYXML
          PkgConfig::CONSOLE_BRIDGE)
