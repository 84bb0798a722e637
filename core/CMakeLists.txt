# The layers of core/ (docs/conventions.md, "Layers"), lowest first. The field runtime's
# library is the first nine; vantage_core adds the simulator, calibration, replay and
# authoring on top and is what the tools link.
#
# vantage_runtime: what an application at a viewing spot links (the site, the sensor and
# camera inputs, the drift compensation, the C interface). Shared, so that engines with a
# foreign-function interface can load it; installed with its headers, a CMake package
# (Vantage::runtime) and a pkg-config file (top-level CMakeLists.txt). No GLFW, ImGui or
# OpenGL here (tests/core/no_gui_includes checks it), and nothing of the layers above it
# (-Wl,--no-undefined and tests/core/<layer>/layering check that).
add_library(vantage_runtime SHARED
  util/atomic_file.cpp
  util/atomic_file.h
  util/base64.cpp
  util/base64.h
  util/bounded_file.cpp
  util/bounded_file.h
  util/bounded_json.cpp
  util/bounded_json.h
  util/clock.cpp
  util/clock.h
  util/json_value.cpp
  util/json_value.h
  util/confined_path.cpp
  util/confined_path.h
  util/file_lock.cpp
  util/file_lock.h
  util/file_stamp.h
  util/folder_listing.cpp
  util/folder_listing.h
  util/image_header.cpp
  util/image_header.h
  util/json_pointer.h
  util/json_text.h
  util/message_text.h
  util/sha256.cpp
  util/sha256.h
  util/simple_yaml.cpp
  util/simple_yaml.h
  util/svg_plot.cpp
  util/svg_plot.h
  util/text.h
  math/direction.cpp
  math/direction.h
  math/error_stats.cpp
  math/error_stats.h
  math/rotation.cpp
  math/rotation.h
  math/sample_rate.h
  math/timed_interpolation.h
  sensor/camera.cpp
  sensor/camera.h
  sensor/panorama.cpp
  sensor/panorama.h
  sensor/sensor_calibration.cpp
  sensor/sensor_calibration.h
  sensor/sensor_extrapolation.cpp
  sensor/sensor_extrapolation.h
  sensor/sensor_track.cpp
  sensor/sensor_track.h
  sensor/source.h
  vision/great_circle_edge.cpp
  vision/great_circle_edge.h
  vision/landmark.cpp
  vision/landmark.h
  vision/landmark_selector.cpp
  vision/landmark_selector.h
  vision/template_matcher.cpp
  vision/template_matcher.h
  vision/template_rotation.cpp
  vision/template_rotation.h
  vision/traced_wireframe.cpp
  vision/traced_wireframe.h
  vision/wireframe.cpp
  vision/wireframe.h
  vision/view_registration.cpp
  vision/view_registration.h
  vision/visual_gyro.cpp
  vision/visual_gyro.h
  vision/wireframe_alignment.cpp
  vision/wireframe_alignment.h
  runtime/correction_filter.cpp
  runtime/correction_filter.h
  runtime/drift_compensator.cpp
  runtime/drift_compensator.h
  runtime/drift_corrector.cpp
  runtime/drift_corrector.h
  runtime/observation_reason.cpp
  runtime/observation_reason.h
  runtime/registration_error.cpp
  runtime/registration_error.h
  io/background_recording_writer.cpp
  io/background_recording_writer.h
  io/camera_import.cpp
  io/camera_import.h
  io/dataset_import.cpp
  io/dataset_import.h
  io/live_camera.cpp
  io/live_camera.h
  io/live_source.cpp
  io/live_source.h
  io/live_source_error.h
  io/png_frame_writer.cpp
  io/png_frame_writer.h
  io/recording.cpp
  io/recording.h
  io/sensor_input.cpp
  io/sensor_input.h
  io/sensor_intake.cpp
  io/sensor_intake.h
  io/sensor_line.cpp
  io/sensor_line.h
  io/serial_sensor_reader.cpp
  io/serial_sensor_reader.h
  io/source_runner.cpp
  io/source_runner.h
  io/stream_clock.cpp
  io/stream_clock.h
  io/udp_sensor_receiver.cpp
  io/udp_sensor_receiver.h
  site/site.h
  site/site_document.cpp
  site/site_document.h
  site/site_file.cpp
  site/site_file.h
  site/site_readiness.cpp
  site/site_readiness.h
  site/site_warnings.cpp
  site/site_warnings.h
  field/camera_feed.cpp
  field/camera_feed.h
  field/field_faults.cpp
  field/field_faults.h
  field/field_runtime.cpp
  field/field_runtime.h
  field/field_session.cpp
  field/field_session.h
  field/orientation_predictor.cpp
  field/orientation_predictor.h
  field/pose_line.cpp
  field/pose_line.h
  field/pose_output.cpp
  field/pose_output.h
  capi/vantage_runtime.cpp
  capi/vantage_runtime.h
)
add_library(Vantage::runtime ALIAS vantage_runtime)
set_target_properties(vantage_runtime PROPERTIES
  EXPORT_NAME runtime
  VERSION ${PROJECT_VERSION}
  # 0.x: every minor version may change the ABI.
  SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
target_include_directories(vantage_runtime PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/vantage>)
set_property(SOURCE site/site_file.cpp capi/vantage_runtime.cpp APPEND PROPERTY
             COMPILE_DEFINITIONS VANTAGE_VERSION="${PROJECT_VERSION}")
# Its public headers need Eigen, OpenCV's core and nlohmann-json; the rest stays inside.
target_link_libraries(vantage_runtime
  PUBLIC Eigen3::Eigen opencv_core nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE vantage_warnings opencv_imgproc opencv_imgcodecs opencv_videoio opencv_video
          TinyGLTF::TinyGLTF)
if(NOT VANTAGE_SANITIZE)
  # Every symbol it uses is in what it links (the sanitizers' runtime is the executable's).
  target_link_options(vantage_runtime PRIVATE -Wl,--no-undefined)
endif()

# vantage_core: the library every executable of this project shares (shared in the
# sanitizer build: see the end of this file).
if(VANTAGE_SANITIZE)
  set(VANTAGE_CORE_TYPE SHARED)
else()
  set(VANTAGE_CORE_TYPE STATIC)
endif()
add_library(vantage_core ${VANTAGE_CORE_TYPE}
  sim/head_motion.cpp
  sim/head_motion.h
  sim/head_pose_provider.cpp
  sim/head_pose_provider.h
  sim/sensor_model.cpp
  sim/sensor_model.h
  sim/sim_random.h
  sim/simulator.cpp
  sim/simulator.h
  calibration/calibration_assistant.cpp
  calibration/calibration_assistant.h
  calibration/calibration_correspondences.cpp
  calibration/calibration_correspondences.h
  calibration/edge_refinement.cpp
  calibration/edge_refinement.h
  calibration/edge_views.cpp
  calibration/edge_views.h
  calibration/landmark_adjustment.cpp
  calibration/landmark_adjustment.h
  calibration/landmark_registration.cpp
  calibration/landmark_registration.h
  calibration/sensor_latency.cpp
  calibration/sensor_latency.h
  replay/check_points.cpp
  replay/check_points.h
  replay/landmark_score_drift.cpp
  replay/landmark_score_drift.h
  replay/live_verification.cpp
  replay/live_verification.h
  replay/replay.cpp
  replay/replay.h
  replay/replay_frame.cpp
  replay/replay_frame.h
  authoring/action_result.h
  authoring/alignment_score.cpp
  authoring/alignment_score.h
  authoring/assistant_observations.cpp
  authoring/assistant_observations.h
  authoring/authoring_session.cpp
  authoring/authoring_session.h
  authoring/auto_refine.cpp
  authoring/auto_refine.h
  authoring/calibration_workflow.cpp
  authoring/calibration_workflow.h
  authoring/document_files.cpp
  authoring/document_files.h
  authoring/landmark_editor.cpp
  authoring/landmark_editor.h
  authoring/model_placement.cpp
  authoring/model_placement.h
  authoring/new_spot.cpp
  authoring/new_spot.h
  authoring/operator_messages.h
  authoring/project_file.cpp
  authoring/project_commands.cpp
  authoring/project_commands.h
  authoring/project_file.h
  authoring/project_source.cpp
  authoring/project_source.h
  authoring/recent_files.cpp
  authoring/recent_files.h
  authoring/recovery_file.cpp
  authoring/recovery_file.h
  authoring/remembered_folders.cpp
  authoring/remembered_folders.h
  authoring/site_setup.cpp
  authoring/site_setup.h
  authoring/site_wireframes.cpp
  authoring/site_wireframes.h
  authoring/source_feed.cpp
  authoring/source_feed.h
  authoring/state_file.cpp
  authoring/state_file.h
  authoring/trace_editor.cpp
  authoring/trace_editor.h
  authoring/unsaved_work_guard.cpp
  authoring/unsaved_work_guard.h
  authoring/verification_run.cpp
  authoring/verification_run.h
)
target_include_directories(vantage_core PUBLIC ${PROJECT_SOURCE_DIR})
set_property(SOURCE authoring/project_file.cpp APPEND PROPERTY COMPILE_DEFINITIONS
             VANTAGE_DEFAULT_DATA_DIR="${VANTAGE_DATA_DIR}")
target_link_libraries(vantage_core
  PUBLIC vantage_runtime opencv_imgproc opencv_imgcodecs opencv_videoio
  PRIVATE vantage_warnings opencv_calib3d)

# Most of a library file's compile is parsing Eigen's and OpenCV's headers; each library
# parses them once into a precompiled header (VANTAGE_PRECOMPILED_HEADERS).
set(VANTAGE_PCH_HEADERS <algorithm> <cmath> <cstdint> <functional> <map> <memory> <optional>
    <sstream> <string> <vector> <Eigen/Dense> <Eigen/Geometry> <opencv2/core.hpp>
    <opencv2/imgproc.hpp>)
set(VANTAGE_PCH_HEADERS ${VANTAGE_PCH_HEADERS} PARENT_SCOPE)
if(VANTAGE_PRECOMPILED_HEADERS)
  target_precompile_headers(vantage_runtime PRIVATE ${VANTAGE_PCH_HEADERS})
  target_precompile_headers(vantage_core PRIVATE ${VANTAGE_PCH_HEADERS})
endif()

# The readers tests/fuzz drives, instrumented for libFuzzer's coverage; only these: the
# instrumentation of every comparison would slow the tests' image work. clang takes no
# precompiled header made without it.
if(VANTAGE_BUILD_FUZZERS)
  set(fuzzed util/base64.cpp util/bounded_file.cpp util/bounded_json.cpp util/confined_path.cpp
      util/image_header.cpp util/json_value.cpp io/live_source.cpp io/recording.cpp
      io/sensor_line.cpp site/site_file.cpp vision/wireframe.cpp authoring/model_placement.cpp
      authoring/project_file.cpp)
  set_property(SOURCE ${fuzzed} APPEND PROPERTY COMPILE_OPTIONS -fsanitize=fuzzer-no-link)
  set_property(SOURCE ${fuzzed} PROPERTY SKIP_PRECOMPILE_HEADERS ON)
endif()

# Under the sanitizers (a Debug build, -O0) the libraries compile at -O1, or the image-heavy
# tests run several times slower; tests and tools stay at -O0, which compiles their
# nlohmann-json, CLI11 and GoogleTest code instrumented in half the time (site_file_test.cpp
# 17 s against 35 s). An -O0 file's copies of inline functions (Eigen's, std::clamp) must not
# stand in for the library's: a test executable linking a static vantage_core kept its own
# slow copies for the library's calls too (auto_refine 2.7x slower), so here vantage_core is
# shared and both libraries bind their calls to their own copies (-Bsymbolic-functions).
if(VANTAGE_SANITIZE)
  foreach(library vantage_runtime vantage_core)
    target_compile_options(${library} PRIVATE -O1)
    target_link_options(${library} PRIVATE -Wl,-Bsymbolic-functions)
  endforeach()
endif()
