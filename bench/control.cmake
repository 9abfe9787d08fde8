# wbe_bench_control: one control cycle of core/control.hpp (right arm, impedance with the 2 Hz
# low-pass) and the gravity feed-forward. Included from bench/CMakeLists.txt.
add_executable(wbe_bench_control ${CMAKE_CURRENT_LIST_DIR}/control_bench.cpp)
target_link_libraries(wbe_bench_control PRIVATE wbe::core wbe::resolver benchmark::benchmark
                                                wbe::warnings)
