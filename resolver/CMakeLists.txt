# wbe_resolver: finds a robot's URDF by name (resolver.hpp) for the applications: the `wbe`
# program, the tests and the benchmarks. Not installed and not part of wbe::core: it compiles in
# this source tree's path (for the project-local .deps/icub-models) and knows pip's layout.
add_library(wbe_resolver STATIC src/resolver.cpp)
add_library(wbe::resolver ALIAS wbe_resolver)
target_include_directories(wbe_resolver PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(wbe_resolver PRIVATE wbe::warnings)
target_compile_definitions(wbe_resolver PRIVATE WBE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
