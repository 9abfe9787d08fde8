# wbe_core: model, kinematics, dynamics, estimator, controllers. Eigen and urdfdom only.
add_library(wbe_core
  src/spatial.cpp
  src/urdf_loader.cpp
  src/model.cpp
  src/dynamics.cpp
  src/resolver.cpp
  src/estimator.cpp
  src/control.cpp
  src/actuation.cpp
  src/control_setup.cpp
  src/wire_names.cpp)
add_library(wbe::core ALIAS wbe_core)
target_include_directories(wbe_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(wbe_core
  PUBLIC Eigen3::Eigen
  PRIVATE wbe::warnings urdfdom::urdfdom_model PkgConfig::TINYXML PkgConfig::CONSOLE_BRIDGE)
target_compile_definitions(wbe_core PRIVATE WBE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
