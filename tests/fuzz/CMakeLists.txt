# libFuzzer targets, built with clang only (-DVANTAGE_BUILD_FUZZERS=ON, CXX=clang++); scripts/fuzz.sh
# configures a separate build folder, builds them and runs them.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "VANTAGE_BUILD_FUZZERS needs clang for libFuzzer: configure with "
                      "CXX=clang++ (see scripts/fuzz.sh)")
endif()

set(VANTAGE_FUZZ_SANITIZERS -fsanitize=address,undefined -fno-sanitize-recover=undefined
    -fno-omit-frame-pointer)

# The site loader and what it calls, instrumented for coverage; nothing else of vantage_core
# (it links OpenCV's core, imgproc and imgcodecs only). FUZZING_BUILD_MODE_UNSAFE_FOR_PRODUCTION
# lets inputs with a wrong template sha256 through to the PNG decoder, which a fuzzer could
# otherwise never reach.
set(core ${PROJECT_SOURCE_DIR}/core)
add_library(vantage_fuzz_site STATIC
  ${core}/util/atomic_file.cpp
  ${core}/base64.cpp
  ${core}/sensor/camera.cpp
  ${core}/runtime/drift_corrector.cpp
  ${core}/vision/landmark.cpp
  ${core}/math/rotation.cpp
  ${core}/sensor/sensor_calibration.cpp
  ${core}/sha256.cpp
  ${core}/site/site_file.cpp
  ${core}/vision/template_matcher.cpp
)
target_include_directories(vantage_fuzz_site PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(vantage_fuzz_site PRIVATE FUZZING_BUILD_MODE_UNSAFE_FOR_PRODUCTION
                           VANTAGE_VERSION="${PROJECT_VERSION}")
target_compile_options(vantage_fuzz_site PRIVATE -fsanitize=fuzzer-no-link
                       ${VANTAGE_FUZZ_SANITIZERS})
target_link_libraries(vantage_fuzz_site
  PUBLIC Eigen3::Eigen opencv_core opencv_imgproc opencv_imgcodecs nlohmann_json::nlohmann_json
  PRIVATE vantage_warnings)

add_executable(fuzz_site_loader fuzz_site_loader.cpp)
target_compile_options(fuzz_site_loader PRIVATE -fsanitize=fuzzer ${VANTAGE_FUZZ_SANITIZERS})
target_link_options(fuzz_site_loader PRIVATE -fsanitize=fuzzer ${VANTAGE_FUZZ_SANITIZERS})
target_link_libraries(fuzz_site_loader PRIVATE vantage_fuzz_site vantage_warnings)
