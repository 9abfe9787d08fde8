# A project outside wbe that uses its installed CMake package, as a user would:
#   cmake -S tests/install/consumer -B build -DCMAKE_PREFIX_PATH=<wbe's install prefix>
# wbe_consumer links wbe::core only; with -DWBE_CONSUMER_SIM=ON, wbe_consumer_sim also links
# wbe::sim. Run by the ctest test install.consumer (tests/install/run_consumer_test.cmake).
cmake_minimum_required(VERSION 3.25)
project(wbe_consumer LANGUAGES CXX)

option(WBE_CONSUMER_SIM "Also build wbe_consumer_sim against wbe::sim" OFF)
option(WBE_CONSUMER_WERROR "Warnings as errors" OFF)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

if(WBE_CONSUMER_SIM)
  find_package(wbe 0.1 REQUIRED COMPONENTS core sim)
else()
  find_package(wbe 0.1 REQUIRED COMPONENTS core)
endif()

set(warnings -Wall -Wextra -Wpedantic $<$<BOOL:${WBE_CONSUMER_WERROR}>:-Werror>)

add_executable(wbe_consumer main.cpp)
target_link_libraries(wbe_consumer PRIVATE wbe::core)
target_compile_options(wbe_consumer PRIVATE ${warnings})

if(WBE_CONSUMER_SIM)
  add_executable(wbe_consumer_sim sim_main.cpp)
  target_link_libraries(wbe_consumer_sim PRIVATE wbe::sim)
  target_compile_options(wbe_consumer_sim PRIVATE ${warnings})
endif()
