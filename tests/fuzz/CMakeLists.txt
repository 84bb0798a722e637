# libFuzzer targets, built with clang only (-DVANTAGE_BUILD_FUZZERS=ON, CXX=clang++); scripts/fuzz.sh
# configures a separate build folder, builds them and runs them.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "VANTAGE_BUILD_FUZZERS needs clang for libFuzzer: configure with "
                      "CXX=clang++ (see scripts/fuzz.sh)")
endif()

set(VANTAGE_FUZZ_SANITIZERS -fsanitize=address,undefined -fno-sanitize-recover=undefined
    -fno-omit-frame-pointer)

# The readers and what they call, instrumented for coverage; nothing else of vantage_core.
# FUZZING_BUILD_MODE_UNSAFE_FOR_PRODUCTION lets site inputs with a wrong template sha256
# through to the PNG decoder, which a fuzzer could otherwise never reach.
set(core ${PROJECT_SOURCE_DIR}/core)
add_library(vantage_fuzz_core STATIC
  ${core}/util/atomic_file.cpp
  ${core}/util/base64.cpp
  ${core}/util/bounded_file.cpp
  ${core}/util/bounded_json.cpp
  ${core}/util/json_value.cpp
  ${core}/util/clock.cpp
  ${core}/util/confined_path.cpp
  ${core}/util/image_header.cpp
  ${core}/util/sha256.cpp
  ${core}/math/direction.cpp
  ${core}/math/rotation.cpp
  ${core}/sensor/camera.cpp
  ${core}/sensor/sensor_calibration.cpp
  ${core}/vision/landmark.cpp
  ${core}/vision/template_matcher.cpp
  ${core}/vision/wireframe.cpp
  ${core}/runtime/drift_corrector.cpp
  ${core}/io/live_camera.cpp
  ${core}/io/live_source.cpp
  ${core}/io/sensor_intake.cpp
  ${core}/io/sensor_line.cpp
  ${core}/io/stream_clock.cpp
  ${core}/io/udp_sensor_receiver.cpp
  ${core}/io/png_frame_writer.cpp
  ${core}/io/recording.cpp
  ${core}/sim/sensor_model.cpp
  ${core}/site/site_file.cpp
  ${core}/authoring/model_placement.cpp
  ${core}/authoring/project_file.cpp
)
target_include_directories(vantage_fuzz_core PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(vantage_fuzz_core PRIVATE FUZZING_BUILD_MODE_UNSAFE_FOR_PRODUCTION
                           VANTAGE_VERSION="${PROJECT_VERSION}"
                           VANTAGE_DEFAULT_DATA_DIR="${VANTAGE_DATA_DIR}")
target_compile_options(vantage_fuzz_core PRIVATE -fsanitize=fuzzer-no-link
                       ${VANTAGE_FUZZ_SANITIZERS})
target_link_libraries(vantage_fuzz_core
  PUBLIC Eigen3::Eigen opencv_core opencv_imgproc opencv_imgcodecs opencv_videoio opencv_calib3d
         nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE vantage_warnings TinyGLTF::TinyGLTF)

# One fuzzer per reader: fuzz_<name> from fuzz_<name>.cpp; scripts/fuzz.sh runs each on its
# seed corpus tests/fuzz/corpus/<name>/.
foreach(name site_loader json_reader project_reader gltf_loader recording_reader)
  add_executable(fuzz_${name} fuzz_${name}.cpp)
  target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer ${VANTAGE_FUZZ_SANITIZERS})
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer ${VANTAGE_FUZZ_SANITIZERS})
  target_link_libraries(fuzz_${name} PRIVATE vantage_fuzz_core vantage_warnings)
endforeach()
