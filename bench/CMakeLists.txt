# Google Benchmark timings of the per-frame matching step and the visual gyro's step against
# OpenCV baselines, and of writing a recording against the single-threaded PNG writer.
find_package(benchmark REQUIRED)
add_executable(vantage_bench bench_correction.cpp bench_matching.cpp bench_recording.cpp
                             bench_rotation.cpp bench_simulator.cpp bench_visual_gyro.cpp)
# opencv_video: the ECC baseline of bench_rotation.cpp and the tracking of
# bench_visual_gyro.cpp; opencv_calib3d: the latter's homography.
target_link_libraries(vantage_bench PRIVATE benchmark::benchmark vantage_core vantage_warnings
                                            opencv_video opencv_calib3d)
target_compile_definitions(vantage_bench PRIVATE VANTAGE_DATA_DIR="${VANTAGE_DATA_DIR}")
