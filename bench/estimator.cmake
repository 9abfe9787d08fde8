# wbe_bench_estimator: one estimator sample on iCubGenova04 (4 sensors, 5 contacts), beside a
# core RNEA of the same model in the same run. Included from bench/CMakeLists.txt. The per-limb
# view's limbs come from config/icub.yaml (tests/common/icub_limbs.cpp, compiled in here so the
# benchmarks build without the tests).
add_executable(wbe_bench_estimator ${CMAKE_CURRENT_LIST_DIR}/estimator_bench.cpp
                                   ${PROJECT_SOURCE_DIR}/tests/common/icub_limbs.cpp)
target_include_directories(wbe_bench_estimator PRIVATE ${PROJECT_SOURCE_DIR}/tests/common)
target_compile_definitions(wbe_bench_estimator PRIVATE WBE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(wbe_bench_estimator PRIVATE wbe::core wbe::resolver wbe::yaml benchmark::benchmark
                                                  wbe::warnings)
