vantage_add_test(core rotation rotation_test.cpp)
vantage_add_test(core camera camera_test.cpp)
vantage_add_test(core panorama panorama_test.cpp)
vantage_add_test(core sensor_calibration sensor_calibration_test.cpp)
vantage_add_test(core calibration_assistant calibration_assistant_test.cpp)
vantage_add_test(core encoding encoding_test.cpp)
vantage_add_test(core atomic_file atomic_file_test.cpp)
vantage_add_test(core site_file site_file_test.cpp)
vantage_add_test(core recording recording_test.cpp)
vantage_add_test(core dataset_import dataset_import_test.cpp)
vantage_add_test(core sensor_model sensor_model_test.cpp)
vantage_add_test(core head_motion head_motion_test.cpp)
vantage_add_test(core simulator simulator_test.cpp)
vantage_add_test(core landmark landmark_test.cpp)
vantage_add_test(core drift_corrector drift_corrector_test.cpp)
vantage_add_test(core drift_compensator drift_compensator_test.cpp)
vantage_add_test(core site_document site_document_test.cpp)
vantage_add_test(core registration_error registration_error_test.cpp)
vantage_add_test(core template_matcher template_matcher_test.cpp)
vantage_add_test(core project_file project_file_test.cpp)
vantage_add_test(core recovery_file recovery_file_test.cpp)
vantage_add_test(core live_source live_source_test.cpp)
# Opening a device index probes every capture backend; OpenCV's gphoto2 backend leaks in
# libgphoto2's USB scan (LeakSanitizer sees it). The test is about V4L2 and files.
set_property(TEST core/live_source APPEND PROPERTY ENVIRONMENT "OPENCV_VIDEOIO_PRIORITY_GPHOTO2=0")
vantage_add_test(core error_stats error_stats_test.cpp)
vantage_add_test(core svg_plot svg_plot_test.cpp)
# GCC 12 reports a false maybe-uninitialized inside libstdc++'s <regex> (std::function in
# its automaton) at -O1 with the sanitizers; the test's own code is not concerned.
set_source_files_properties(svg_plot_test.cpp PROPERTIES COMPILE_OPTIONS -Wno-maybe-uninitialized)
vantage_add_test(core track_run track_run_test.cpp)
vantage_add_test(core simulator_prefix simulator_prefix_test.cpp)
vantage_add_test(core landmark_registration landmark_registration_test.cpp)

# The core never sees a window: no GLFW, ImGui or OpenGL header anywhere under core/.
add_test(NAME core/no_gui_includes
         COMMAND ${CMAKE_COMMAND} -DDIR=${PROJECT_SOURCE_DIR}/core
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_no_gui_includes.cmake)

# Every C++ file is formatted with the repository's .clang-format.
find_program(CLANG_FORMAT NAMES clang-format clang-format-14)
if(CLANG_FORMAT)
  add_test(NAME core/clang_format
           COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR} -DCLANG_FORMAT=${CLANG_FORMAT}
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/check_format.cmake)
endif()
vantage_add_test(core wireframe wireframe_test.cpp)
vantage_add_test(core wireframe_alignment wireframe_alignment_test.cpp)
vantage_add_test(core portland_rooftop_model portland_rooftop_model_test.cpp)
vantage_add_test(core authoring_session authoring_session_test.cpp)
vantage_add_test(core authoring_landmarks authoring_landmarks_test.cpp)
vantage_add_test(core source_runner source_runner_test.cpp)
vantage_add_test(core head_pose_source head_pose_source_test.cpp)
vantage_add_test(core project_source project_source_test.cpp)
vantage_add_test(core recording_seek recording_seek_test.cpp)
