# vantage_core: the library every executable shares. No GLFW, ImGui or OpenGL here
# (tests/core/no_gui_includes checks it).
add_library(vantage_core STATIC
  util/atomic_file.cpp
  util/atomic_file.h
  util/base64.cpp
  util/base64.h
  util/clock.cpp
  util/clock.h
  util/json_text.h
  util/message_text.h
  util/sha256.cpp
  util/sha256.h
  util/svg_plot.cpp
  util/svg_plot.h
  math/direction.cpp
  math/direction.h
  math/error_stats.cpp
  math/error_stats.h
  math/rotation.cpp
  math/rotation.h
  sensor/camera.cpp
  sensor/camera.h
  sensor/panorama.cpp
  sensor/panorama.h
  sensor/sensor_calibration.cpp
  sensor/sensor_calibration.h
  sensor/sensor_track.cpp
  sensor/sensor_track.h
  sensor/source.h
  vision/landmark.cpp
  vision/landmark.h
  vision/landmark_selector.cpp
  vision/landmark_selector.h
  vision/template_matcher.cpp
  vision/template_matcher.h
  vision/wireframe.cpp
  vision/wireframe.h
  vision/wireframe_alignment.cpp
  vision/wireframe_alignment.h
  runtime/drift_compensator.cpp
  runtime/drift_compensator.h
  runtime/drift_corrector.cpp
  runtime/drift_corrector.h
  runtime/registration_error.cpp
  runtime/registration_error.h
  io/dataset_import.cpp
  io/dataset_import.h
  io/live_source.cpp
  io/live_source.h
  io/recording.cpp
  io/recording.h
  io/source_runner.cpp
  io/source_runner.h
  sim/head_motion.cpp
  sim/head_motion.h
  sim/head_pose_provider.cpp
  sim/head_pose_provider.h
  sim/sensor_model.cpp
  sim/sensor_model.h
  sim/sim_random.h
  sim/simulator.cpp
  sim/simulator.h
  site/site.h
  site/site_document.cpp
  site/site_document.h
  site/site_file.cpp
  site/site_file.h
  calibration/calibration_assistant.cpp
  calibration/calibration_assistant.h
  calibration/calibration_correspondences.cpp
  calibration/calibration_correspondences.h
  calibration/landmark_registration.cpp
  calibration/landmark_registration.h
  replay/live_verification.cpp
  replay/live_verification.h
  replay/replay.cpp
  replay/replay.h
  authoring/authoring_landmarks.cpp
  authoring/authoring_session.cpp
  authoring/authoring_session.h
  authoring/project_file.cpp
  authoring/project_file.h
  authoring/project_source.cpp
  authoring/project_source.h
  authoring/recent_files.cpp
  authoring/recent_files.h
  authoring/recovery_file.cpp
  authoring/recovery_file.h
)
target_include_directories(vantage_core PUBLIC ${PROJECT_SOURCE_DIR})
set_property(SOURCE site/site_file.cpp APPEND PROPERTY COMPILE_DEFINITIONS VANTAGE_VERSION="${PROJECT_VERSION}")
set_property(SOURCE authoring/project_file.cpp APPEND PROPERTY COMPILE_DEFINITIONS
             VANTAGE_DEFAULT_DATA_DIR="${VANTAGE_DATA_DIR}")
target_link_libraries(vantage_core
  PUBLIC Eigen3::Eigen opencv_core opencv_imgproc opencv_imgcodecs opencv_videoio
         nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE vantage_warnings opencv_calib3d TinyGLTF::TinyGLTF)
