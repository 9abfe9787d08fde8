# wbe_bench_replay: the per-line costs of `wbe replay` (bench/replay_bench.cpp): parsing with
# simdjson and with the reference reader, the estimate, the output record. Included from
# bench/CMakeLists.txt with the service.
add_executable(wbe_bench_replay ${CMAKE_CURRENT_LIST_DIR}/replay_bench.cpp)
target_link_libraries(wbe_bench_replay PRIVATE wbe::service wbe::core wbe::resolver
                                               benchmark::benchmark wbe::warnings)
