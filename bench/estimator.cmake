# wbe_bench_estimator: one estimator sample on iCubGenova04 (4 sensors, 5 contacts), beside a
# core RNEA of the same model in the same run. Included from bench/CMakeLists.txt.
add_executable(wbe_bench_estimator ${CMAKE_CURRENT_LIST_DIR}/estimator_bench.cpp)
target_link_libraries(wbe_bench_estimator PRIVATE wbe::core wbe::resolver benchmark::benchmark
                                                  wbe::warnings)
