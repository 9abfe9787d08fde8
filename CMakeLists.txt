cmake_minimum_required(VERSION 3.25)
project(wbe VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Whole-body estimation for the iCub humanoid")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(WBE_BUILD_SIM "Build wbe::sim, the Bullet iCub plant (needs Bullet, yaml-cpp)" ON)
option(WBE_BUILD_SERVICE
       "Build the wbe program (needs wbe::sim, Cyclone DDS, CLI11, nlohmann_json, yaml-cpp, OpenMP)"
       ON)
option(WBE_BUILD_TESTS "Build the GoogleTest suites" ON)
option(WBE_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(WBE_WERROR "Treat warnings as errors (the ci preset turns this on)" OFF)
option(WBE_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
option(WBE_BUILD_FUZZ
       "Build the libFuzzer targets of tests/fuzz and only what they need (clang; the fuzz preset)"
       OFF)

if(WBE_BUILD_SERVICE AND NOT WBE_BUILD_SIM)
  message(FATAL_ERROR "WBE_BUILD_SERVICE=ON needs WBE_BUILD_SIM=ON (`wbe sim` and `wbe "
                      "experiment` run the plant); turn both off for the libraries alone")
endif()

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# One interface target carries the project's warning and sanitizer flags.
add_library(wbe_warnings INTERFACE)
add_library(wbe::warnings ALIAS wbe_warnings)
target_compile_options(wbe_warnings INTERFACE
  $<$<COMPILE_LANGUAGE:CXX>:-Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wconversion
     -Wno-sign-conversion>
  $<$<COMPILE_LANGUAGE:C>:-Wall -Wextra>
  $<$<BOOL:${WBE_WERROR}>:-Werror>)

if(WBE_BUILD_FUZZ)
  # Every library instrumented for coverage, ASan and UBSan; the targets link -fsanitize=fuzzer.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

if(WBE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

# wbe::core's dependencies, always needed. tinyxml and console_bridge come with urdfdom (Debian's
# liburdfdom-dev depends on them); core uses them directly.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(urdfdom REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(TINYXML REQUIRED IMPORTED_TARGET tinyxml)
pkg_check_modules(CONSOLE_BRIDGE REQUIRED IMPORTED_TARGET console_bridge)

if(WBE_BUILD_SIM OR WBE_BUILD_SERVICE OR WBE_BUILD_FUZZ)
  find_package(yaml-cpp REQUIRED)  # wbe::yaml, the configuration files' reader
endif()
if(WBE_BUILD_SIM)
  pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet-float64)
endif()
if(WBE_BUILD_SERVICE)
  find_package(OpenMP REQUIRED)
  find_package(nlohmann_json 3 REQUIRED)
  find_package(CLI11 REQUIRED)
  find_package(CycloneDDS REQUIRED)
  find_package(simdjson REQUIRED)  # the replay's JSON reader (service/replay_json_fast.hpp)
endif()
if(WBE_BUILD_FUZZ AND NOT WBE_BUILD_SERVICE)
  find_package(nlohmann_json 3 REQUIRED)
  find_package(CycloneDDS REQUIRED)  # the DDS message types (idlc), not a participant
  find_package(simdjson REQUIRED)    # the replay line parser's reader
endif()

add_subdirectory(core)
if(WBE_BUILD_SIM OR WBE_BUILD_SERVICE OR WBE_BUILD_FUZZ)
  add_subdirectory(yaml)  # the strict YAML reader of every configuration file
endif()
if(WBE_BUILD_SIM)
  add_subdirectory(sim)
endif()
if(WBE_BUILD_SERVICE)
  add_subdirectory(idl)
  add_subdirectory(service)
elseif(WBE_BUILD_FUZZ)
  add_subdirectory(idl)
endif()
# The robot-model resolver is the applications' (the program, tests, benchmarks), not core's.
if(WBE_BUILD_SIM OR WBE_BUILD_SERVICE OR WBE_BUILD_TESTS OR WBE_BUILD_BENCHMARKS OR WBE_BUILD_FUZZ)
  add_subdirectory(resolver)
endif()

include(cmake/install.cmake)

if(WBE_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()

if(WBE_BUILD_FUZZ)
  enable_testing()
  add_subdirectory(tests/fuzz)
endif()

if(WBE_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
