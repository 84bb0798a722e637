# Applications on an installed Vantage, as an outside project builds them: only
# find_package(Vantage) (configure with -DCMAKE_PREFIX_PATH=<the install prefix>), nothing
# from Vantage's source or build tree. run_examples.sh builds and runs them; CI runs it.
cmake_minimum_required(VERSION 3.16)
project(VantageExamples LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(Vantage 0.1 REQUIRED)

# C++: the field runtime's own classes.
add_executable(replay_recording replay_recording.cpp)
target_link_libraries(replay_recording PRIVATE Vantage::runtime)

# C: the C interface only (core/capi/vantage_runtime.h).
add_executable(c_orientation c_orientation.c)
target_link_libraries(c_orientation PRIVATE Vantage::runtime m)
