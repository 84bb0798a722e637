# One test binary per unit of core/, in folders that mirror core/'s layers, registered as
# "core/<layer>/<unit>" (`ctest -R core/vision/` runs one layer).

# The layers of core/ are VANTAGE_CORE_LAYERS, lowest first (the top-level CMakeLists.txt);
# a file may include its own layer and those before it (docs/conventions.md, "Layers").

# util/
vantage_add_test(core/util encoding util/encoding_test.cpp)
vantage_add_test(core/util atomic_file util/atomic_file_test.cpp)
vantage_add_test(core/util file_lock util/file_lock_test.cpp)
vantage_add_test(core/util svg_plot util/svg_plot_test.cpp)
vantage_add_test(core/util bounded_file util/bounded_file_test.cpp)
vantage_add_test(core/util bounded_json util/bounded_json_test.cpp)
vantage_add_test(core/util confined_path util/confined_path_test.cpp)
vantage_add_test(core/util image_header util/image_header_test.cpp)
vantage_add_test(core/util simple_yaml util/simple_yaml_test.cpp)
vantage_add_test(core/util folder_listing util/folder_listing_test.cpp)
# GCC 12 reports a false maybe-uninitialized inside libstdc++'s <regex> (std::function in
# its automaton) at -O1 with the sanitizers; the test's own code is not concerned.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set_source_files_properties(util/svg_plot_test.cpp PROPERTIES COMPILE_OPTIONS
                              -Wno-maybe-uninitialized)
endif()

# math/
vantage_add_test(core/math rotation math/rotation_test.cpp)
vantage_add_test(core/math error_stats math/error_stats_test.cpp)
vantage_add_test(core/math direction math/direction_test.cpp)
vantage_add_test(core/math timed_interpolation math/timed_interpolation_test.cpp)

# sensor/
vantage_add_test(core/sensor camera sensor/camera_test.cpp)
# It checks the camera model against cv::projectPoints.
target_link_libraries(test_core_sensor_camera PRIVATE opencv_calib3d)
vantage_add_test(core/sensor panorama sensor/panorama_test.cpp)
vantage_add_test(core/sensor sensor_calibration sensor/sensor_calibration_test.cpp)
vantage_add_test(core/sensor sensor_extrapolation sensor/sensor_extrapolation_test.cpp)

# vision/
vantage_add_test(core/vision great_circle_edge vision/great_circle_edge_test.cpp)
vantage_add_test(core/vision landmark vision/landmark_test.cpp)
vantage_add_test(core/vision template_matcher vision/template_matcher_test.cpp)
vantage_add_test(core/vision template_rotation vision/template_rotation_test.cpp)
# It checks the refinement against cv::findTransformECC.
target_link_libraries(test_core_vision_template_rotation PRIVATE opencv_video)
vantage_add_test(core/vision wireframe vision/wireframe_test.cpp)
vantage_add_test(core/vision view_registration vision/view_registration_test.cpp)
vantage_add_test(core/vision visual_gyro vision/visual_gyro_test.cpp)
vantage_add_test(core/vision wireframe_alignment vision/wireframe_alignment_test.cpp)
vantage_add_test(core/vision ready_models vision/ready_models_test.cpp)

# runtime/
vantage_add_test(core/runtime correction_filter runtime/correction_filter_test.cpp)
vantage_add_test(core/runtime drift_corrector runtime/drift_corrector_test.cpp)
vantage_add_test(core/runtime observation_reason runtime/observation_reason_test.cpp)
vantage_add_test(core/runtime drift_compensator runtime/drift_compensator_test.cpp)
vantage_add_test(core/runtime registration_error runtime/registration_error_test.cpp)

# io/
vantage_add_test(core/io recording io/recording_test.cpp)
vantage_add_test(core/io png_frame_writer io/png_frame_writer_test.cpp)
vantage_add_test(core/io dataset_import io/dataset_import_test.cpp)
vantage_add_test(core/io camera_import io/camera_import_test.cpp)
vantage_add_test(core/io live_source io/live_source_test.cpp)
# Opening a device index probes every capture backend; OpenCV's gphoto2 backend leaks in
# libgphoto2's USB scan (LeakSanitizer sees it). The test is about V4L2 and files.
set_property(TEST core/io/live_source APPEND PROPERTY ENVIRONMENT
             "OPENCV_VIDEOIO_PRIORITY_GPHOTO2=0")
vantage_add_test(core/io source_runner io/source_runner_test.cpp)
vantage_add_test(core/io recording_seek io/recording_seek_test.cpp)
vantage_add_test(core/io sensor_line io/sensor_line_test.cpp)
vantage_add_test(core/io udp_sensor_receiver io/udp_sensor_receiver_test.cpp)
vantage_add_test(core/io serial_sensor_reader io/serial_sensor_reader_test.cpp)
vantage_add_test(core/io background_recording_writer io/background_recording_writer_test.cpp)

# site/
vantage_add_test(core/site site_file site/site_file_test.cpp)
vantage_add_test(core/site site_document site/site_document_test.cpp)
vantage_add_test(core/site site_warnings site/site_warnings_test.cpp)

# field/
vantage_add_test(core/field orientation_predictor field/orientation_predictor_test.cpp)
vantage_add_test(core/field pose_line field/pose_line_test.cpp)
vantage_add_test(core/field field_runtime field/field_runtime_test.cpp)

# capi/
vantage_add_test(core/capi vantage_runtime capi/vantage_runtime_test.cpp)

# sim/
vantage_add_test(core/sim sensor_model sim/sensor_model_test.cpp)
vantage_add_test(core/sim head_motion sim/head_motion_test.cpp)
vantage_add_test(core/sim simulator sim/simulator_test.cpp)
vantage_add_test(core/sim simulator_prefix sim/simulator_prefix_test.cpp)
vantage_add_test(core/sim head_pose_provider sim/head_pose_provider_test.cpp)

# calibration/
vantage_add_test(core/calibration calibration_assistant calibration/calibration_assistant_test.cpp)
vantage_add_test(core/calibration landmark_registration calibration/landmark_registration_test.cpp)
set_tests_properties(core/calibration/landmark_registration PROPERTIES COST ${VANTAGE_SLOW_TEST_COST})
vantage_add_test(core/calibration sensor_latency calibration/sensor_latency_test.cpp)
vantage_add_test(core/calibration edge_refinement calibration/edge_refinement_test.cpp)
set_tests_properties(core/calibration/edge_refinement core/calibration/sensor_latency PROPERTIES
                     COST ${VANTAGE_SLOW_TEST_COST})
vantage_add_test(core/calibration edge_views calibration/edge_views_test.cpp)

# replay/
vantage_add_test(core/replay replay replay/replay_test.cpp)
vantage_add_test(core/replay check_points replay/check_points_test.cpp)
vantage_add_test(core/replay replay_frame replay/replay_frame_test.cpp)
vantage_add_test(core/replay live_verification replay/live_verification_test.cpp)
vantage_add_test(core/replay landmark_score_drift replay/landmark_score_drift_test.cpp)

# authoring/
vantage_add_test(core/authoring project_file authoring/project_file_test.cpp)
vantage_add_test(core/authoring recovery_file authoring/recovery_file_test.cpp)
vantage_add_test(core/authoring authoring_session authoring/authoring_session_test.cpp)
vantage_add_test(core/authoring authoring_landmarks authoring/authoring_landmarks_test.cpp)
vantage_add_test(core/authoring auto_refine authoring/auto_refine_test.cpp)
vantage_add_test(core/authoring assistant_observations authoring/assistant_observations_test.cpp)
set_tests_properties(core/authoring/auto_refine PROPERTIES COST ${VANTAGE_SLOW_TEST_COST})
vantage_add_test(core/authoring project_source authoring/project_source_test.cpp)
vantage_add_test(core/authoring site_wireframes authoring/site_wireframes_test.cpp)
vantage_add_test(core/authoring new_spot authoring/new_spot_test.cpp)
vantage_add_test(core/authoring trace_editor authoring/trace_editor_test.cpp)
vantage_add_test(core/authoring remembered_folders authoring/remembered_folders_test.cpp)
vantage_add_test(core/authoring model_placement authoring/model_placement_test.cpp)
vantage_add_test(core/authoring site_setup authoring/site_setup_test.cpp)
vantage_add_test(core/authoring source_feed authoring/source_feed_test.cpp)

# Each layer includes only itself and the layers before it; nothing under core/ lies outside
# a layer folder.
foreach(layer IN LISTS VANTAGE_CORE_LAYERS)
  add_test(NAME core/${layer}/layering
           COMMAND ${CMAKE_COMMAND} -DCORE=${PROJECT_SOURCE_DIR}/core -DLAYER=${layer}
                   "-DLAYERS=${VANTAGE_CORE_LAYERS}"
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/check_layer_includes.cmake)
endforeach()
add_test(NAME core/layer_folders
         COMMAND ${CMAKE_COMMAND} -DCORE=${PROJECT_SOURCE_DIR}/core "-DLAYERS=${VANTAGE_CORE_LAYERS}"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_layer_includes.cmake)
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

# Their scenes are drawn pixel by pixel by the tests themselves (tests/CMakeLists.txt).
vantage_test_optimized(core/calibration/edge_refinement core/vision/great_circle_edge
                       core/authoring/trace_editor core/sensor/panorama)
