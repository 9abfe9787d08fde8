# wbe_bench_dds_latency: end-to-end latency of `wbe serve` over DDS at 1 kHz (bench/dds_latency.cpp;
# bench/run_dds_latency.sh adds ddsperf for comparison). Included from bench/CMakeLists.txt.
add_executable(wbe_bench_dds_latency ${CMAKE_CURRENT_LIST_DIR}/dds_latency.cpp)
target_link_libraries(wbe_bench_dds_latency PRIVATE wbe::service wbe::core wbe::warnings)
