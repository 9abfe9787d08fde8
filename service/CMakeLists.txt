# wbe_service: the code behind the `wbe` program, shared with tests/service. Each subcommand is one
# source file here (see commands.hpp); add new ones to this list.
add_library(wbe_service
  model_info.cpp
  model_loading.cpp
  table.cpp)
add_library(wbe::service ALIAS wbe_service)
target_include_directories(wbe_service PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/..>)
target_link_libraries(wbe_service
  PUBLIC wbe::core CLI11::CLI11 nlohmann_json::nlohmann_json
  PRIVATE wbe::warnings)

add_executable(wbe main.cpp)
target_link_libraries(wbe PRIVATE wbe::service wbe::warnings)
