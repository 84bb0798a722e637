# vantage_core: the library every executable shares. No GLFW, ImGui or OpenGL here
# (tests/core/no_gui_includes checks it).
add_library(vantage_core STATIC
  atomic_file.cpp
  atomic_file.h
  authoring_landmarks.cpp
  authoring_session.cpp
  authoring_session.h
  base64.cpp
  base64.h
  calibration_assistant.cpp
  calibration_assistant.h
  calibration_correspondences.cpp
  calibration_correspondences.h
  camera.cpp
  camera.h
  dataset_import.cpp
  dataset_import.h
  drift_compensator.cpp
  drift_compensator.h
  drift_corrector.cpp
  drift_corrector.h
  error_stats.cpp
  error_stats.h
  head_motion.cpp
  head_motion.h
  head_pose_source.cpp
  head_pose_source.h
  json_text.h
  landmark.cpp
  landmark.h
  landmark_registration.cpp
  landmark_registration.h
  landmark_selector.cpp
  landmark_selector.h
  live_source.cpp
  live_source.h
  live_verification.cpp
  live_verification.h
  message_text.h
  panorama.cpp
  panorama.h
  project_file.cpp
  project_file.h
  project_source.cpp
  project_source.h
  recent_files.cpp
  recent_files.h
  recording.cpp
  recording.h
  recovery_file.cpp
  recovery_file.h
  registration_error.cpp
  registration_error.h
  rotation.cpp
  rotation.h
  sensor_calibration.cpp
  sensor_calibration.h
  sensor_model.cpp
  sensor_model.h
  sensor_track.cpp
  sensor_track.h
  sha256.cpp
  sha256.h
  sim_random.h
  simulator.cpp
  simulator.h
  source_runner.cpp
  source_runner.h
  site.h
  site_document.cpp
  site_document.h
  site_file.cpp
  site_file.h
  source.h
  svg_plot.cpp
  svg_plot.h
  template_matcher.cpp
  template_matcher.h
  wireframe.cpp
  wireframe_alignment.cpp
  wireframe_alignment.h
  wireframe.h
  track_run.cpp
  track_run.h
)
target_include_directories(vantage_core PUBLIC ${PROJECT_SOURCE_DIR})
set_property(SOURCE site_file.cpp APPEND PROPERTY COMPILE_DEFINITIONS VANTAGE_VERSION="${PROJECT_VERSION}")
set_property(SOURCE project_file.cpp APPEND PROPERTY COMPILE_DEFINITIONS
             VANTAGE_DEFAULT_DATA_DIR="${VANTAGE_DATA_DIR}")
target_link_libraries(vantage_core
  PUBLIC Eigen3::Eigen opencv_core opencv_imgproc opencv_imgcodecs opencv_videoio
         nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE vantage_warnings opencv_calib3d TinyGLTF::TinyGLTF)
