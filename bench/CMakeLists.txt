# Google Benchmark programs (see docs/benchmarks.md and bench/run_core_bench.sh).

# wbe's core dynamics on iCubGenova04 (and, with --dump_reference, wbe's side of the Pinocchio
# cross-check).
add_executable(wbe_bench_core core_bench.cpp wbe_reference.cpp)
target_link_libraries(wbe_bench_core PRIVATE wbe::core wbe::resolver benchmark::benchmark
                                             wbe::warnings)

# --- Optional: the same workload on Pinocchio, side by side ------------------------------------
# Uses the C++ library shipped in Pinocchio's PyPI wheel (`pin`), installed by
# bench/setup_pinocchio.sh into .deps/pin. Never required: without the prefix, or in sanitizer
# builds (the wheel is not instrumented), the target is skipped.
set(WBE_PINOCCHIO_PREFIX "" CACHE PATH
    "cmeel prefix of Pinocchio's wheel (holds include/pinocchio and lib/libpinocchio_default.so); \
empty: auto-detect ${PROJECT_SOURCE_DIR}/.deps/pin/cmeel.prefix")

set(_wbe_pin_prefix "${WBE_PINOCCHIO_PREFIX}")
if(NOT _wbe_pin_prefix)
  set(_wbe_pin_prefix "${PROJECT_SOURCE_DIR}/.deps/pin/cmeel.prefix")
endif()
set(_wbe_pin_header "${_wbe_pin_prefix}/include/pinocchio/algorithm/rnea.hpp")
set(_wbe_pin_libs
    "${_wbe_pin_prefix}/lib/libpinocchio_default.so"
    "${_wbe_pin_prefix}/lib/libpinocchio_parsers.so")

set(_wbe_pin_missing "")
foreach(_file IN ITEMS "${_wbe_pin_header}" "${_wbe_pin_prefix}/include/urdfdom_headers"
                       ${_wbe_pin_libs})
  if(NOT EXISTS "${_file}")
    list(APPEND _wbe_pin_missing "${_file}")
  endif()
endforeach()

if(WBE_SANITIZE)
  message(STATUS "wbe_bench_pinocchio: skipped in sanitizer builds (the Pinocchio wheel is not "
                 "instrumented)")
elseif(_wbe_pin_missing)
  if(WBE_PINOCCHIO_PREFIX)
    message(FATAL_ERROR "WBE_PINOCCHIO_PREFIX=${WBE_PINOCCHIO_PREFIX} lacks: ${_wbe_pin_missing}. "
                        "Run bench/setup_pinocchio.sh, or clear WBE_PINOCCHIO_PREFIX.")
  endif()
  message(STATUS "wbe_bench_pinocchio: skipped (no Pinocchio at ${_wbe_pin_prefix}; "
                 "run bench/setup_pinocchio.sh to enable it)")
else()
  message(STATUS "wbe_bench_pinocchio: using Pinocchio from ${_wbe_pin_prefix}")
  # The Pinocchio program: Pinocchio's headers (as system headers: they are not ours to warn
  # about), the compile definitions its CMake package exports, and Eigen's alignment pinned to the
  # wheel's (built for plain x86-64: 16-byte alignment, malloc already aligned). Without these two,
  # code built with -march=native that frees a model the wheel's URDF parser allocated crashes in
  # Eigen's aligned free. The timed algorithms run in the wheel's library (explicit template
  # instantiations), whatever the flags here. Eigen is the system's 3.4.0 (the wheel was built
  # with 3.4.1; the layouts are the same).
  # It does not link wbe::core: wbe links Debian's urdfdom and the wheel its own, and in one
  # process the wheel's parser would bind to Debian's. wbe's numbers for the cross-check come from
  # running wbe_bench_core --dump_reference (bench/wbe_reference.hpp).
  add_executable(wbe_bench_pinocchio pinocchio_bench.cpp)
  target_include_directories(wbe_bench_pinocchio SYSTEM PRIVATE
    "${_wbe_pin_prefix}/include"
    "${_wbe_pin_prefix}/include/urdfdom_headers")
  target_include_directories(wbe_bench_pinocchio PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(wbe_bench_pinocchio PRIVATE
    BOOST_MPL_LIMIT_LIST_SIZE=30
    BOOST_MPL_LIMIT_VECTOR_SIZE=30
    BOOST_MPL_CFG_NO_PREPROCESSED_HEADERS
    BOOST_FUSION_INVOKE_MAX_ARITY=12
    PINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION
    PINOCCHIO_WITH_URDFDOM
    PINOCCHIO_URDFDOM_HEADERS_MAJOR_VERSION=3
    PINOCCHIO_URDFDOM_HEADERS_MINOR_VERSION=0
    PINOCCHIO_URDFDOM_HEADERS_PATCH_VERSION=0
    EIGEN_MAX_ALIGN_BYTES=16
    EIGEN_MALLOC_ALREADY_ALIGNED=1
    WBE_BENCH_CORE_EXE="$<TARGET_FILE:wbe_bench_core>")
  target_link_libraries(wbe_bench_pinocchio PRIVATE
    Eigen3::Eigen benchmark::benchmark wbe::warnings ${_wbe_pin_libs})
  set_target_properties(wbe_bench_pinocchio PROPERTIES BUILD_RPATH "${_wbe_pin_prefix}/lib")
  add_dependencies(wbe_bench_pinocchio wbe_bench_core)
endif()

# The estimator benchmark (owned with core/src/estimator.cpp).
include(${CMAKE_CURRENT_SOURCE_DIR}/estimator.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/control.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/offset_tracking.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/localisation.cmake)
if(WBE_BUILD_SIM)
  include(${CMAKE_CURRENT_SOURCE_DIR}/sim.cmake)
endif()
if(WBE_BUILD_SERVICE)
  include(${CMAKE_CURRENT_SOURCE_DIR}/dds.cmake)
  include(${CMAKE_CURRENT_SOURCE_DIR}/replay.cmake)
endif()
