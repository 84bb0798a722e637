# Google Benchmark timings of the per-frame matching step against an OpenCV baseline.
find_package(benchmark REQUIRED)
add_executable(vantage_bench bench_correction.cpp bench_matching.cpp)
target_link_libraries(vantage_bench PRIVATE benchmark::benchmark vantage_core vantage_warnings)
