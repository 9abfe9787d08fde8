# wbe_bench_offset_tracking: one OffsetTracker update for the iCub's four sensors, and the
# estimation cycle with and without tracking (docs/benchmarks.md, "Online offset tracking").
add_executable(wbe_bench_offset_tracking ${CMAKE_CURRENT_LIST_DIR}/offset_tracking_bench.cpp)
target_link_libraries(wbe_bench_offset_tracking PRIVATE wbe::core wbe::resolver
                                                        benchmark::benchmark wbe::warnings)
