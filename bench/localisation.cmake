# wbe_bench_localisation: the added cost of contact localisation per estimator sample on
# iCubGenova04 (docs/benchmarks.md, "Contact localisation"). Included from bench/CMakeLists.txt.
add_executable(wbe_bench_localisation ${CMAKE_CURRENT_LIST_DIR}/localisation_bench.cpp)
target_link_libraries(wbe_bench_localisation PRIVATE wbe::core wbe::resolver benchmark::benchmark
                                                     wbe::warnings)
