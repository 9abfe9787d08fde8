# wbe_bench_sim: simulated steps per second of the Bullet plant at 1 ms (full iCub), fixed base
# with actuators and floating base standing on the ground. Included from bench/CMakeLists.txt.
add_executable(wbe_bench_sim ${CMAKE_CURRENT_LIST_DIR}/sim_bench.cpp)
target_link_libraries(wbe_bench_sim PRIVATE wbe::sim wbe::core wbe::resolver benchmark::benchmark
                                            wbe::warnings)
target_compile_definitions(wbe_bench_sim PRIVATE WBE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
