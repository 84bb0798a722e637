# The tool in a real window under Xvfb, driven with xdotool: calibrate the demo during the
# hold, nudge theta_SV, save, quit; then the saved site against the simulator's truth and a
# screenshot with the overlay.
find_program(XVFB_RUN xvfb-run)
find_program(XDOTOOL xdotool)
add_executable(vantage_window_check vantage_window_check.cpp)
target_link_libraries(vantage_window_check PRIVATE vantage_core vantage_warnings)
target_compile_definitions(vantage_window_check PRIVATE VANTAGE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
if(XVFB_RUN AND XDOTOOL)
  add_test(NAME gui/vantage_window
           COMMAND ${XVFB_RUN} -a -s "-screen 0 1280x800x24" bash
                   ${CMAKE_CURRENT_SOURCE_DIR}/vantage_window_test.sh $<TARGET_FILE:vantage>
                   $<TARGET_FILE:vantage_window_check>)
  set_tests_properties(gui/vantage_window PROPERTIES ENVIRONMENT "OPENCV_IO_ENABLE_OPENEXR=1"
                       TIMEOUT 300)
  # Landmarks clicked in the window, verification, export; then vantage-track on the export.
  add_test(NAME gui/vantage_landmarks
           COMMAND ${XVFB_RUN} -a -s "-screen 0 1280x800x24" bash
                   ${CMAKE_CURRENT_SOURCE_DIR}/vantage_landmarks_test.sh $<TARGET_FILE:vantage>
                   $<TARGET_FILE:vantage_window_check> $<TARGET_FILE:vantage-track>)
  set_tests_properties(gui/vantage_landmarks PROPERTIES ENVIRONMENT "OPENCV_IO_ENABLE_OPENEXR=1"
                       TIMEOUT 400 COST ${VANTAGE_SLOW_TEST_COST})
  # theta_SV tuned from the image alone: the head by hand at tilted views, auto-refine (F),
  # the saved theta_SV against the truth.
  add_test(NAME gui/vantage_auto_refine
           COMMAND ${XVFB_RUN} -a -s "-screen 0 1280x800x24" bash
                   ${CMAKE_CURRENT_SOURCE_DIR}/vantage_auto_refine_test.sh $<TARGET_FILE:vantage>
                   $<TARGET_FILE:vantage_window_check>)
  set_tests_properties(gui/vantage_auto_refine PROPERTIES ENVIRONMENT "OPENCV_IO_ENABLE_OPENEXR=1"
                       TIMEOUT 300 COST ${VANTAGE_SLOW_TEST_COST})
  # The same on the courtyard, with the bound the issue sets (0.2 deg).
  add_test(NAME gui/vantage_auto_refine_courtyard
           COMMAND ${XVFB_RUN} -a -s "-screen 0 1280x800x24" bash
                   ${CMAKE_CURRENT_SOURCE_DIR}/vantage_auto_refine_test.sh $<TARGET_FILE:vantage>
                   $<TARGET_FILE:vantage_window_check>)
  set_tests_properties(gui/vantage_auto_refine_courtyard PROPERTIES
                       ENVIRONMENT "OPENCV_IO_ENABLE_OPENEXR=1;VANTAGE_AUTO_REFINE_PROJECT=courtyard;VANTAGE_AUTO_REFINE_BOUND_DEG=0.2"
                       TIMEOUT 300 COST ${VANTAGE_SLOW_TEST_COST})
  # A new viewing spot from the courtyard panorama through the dialog (Ctrl+N), opened.
  add_test(NAME gui/vantage_new_spot
           COMMAND ${XVFB_RUN} -a -s "-screen 0 1280x800x24" bash
                   ${CMAKE_CURRENT_SOURCE_DIR}/vantage_new_spot_test.sh $<TARGET_FILE:vantage>
                   $<TARGET_FILE:vantage_window_check> ${VANTAGE_DATA_DIR}/courtyard.exr)
  set_tests_properties(gui/vantage_new_spot PROPERTIES ENVIRONMENT "OPENCV_IO_ENABLE_OPENEXR=1"
                       TIMEOUT 120)
  # A whole new viewing spot on the courtyard: new, calibrate, trace, refine, landmarks, export.
  add_test(NAME gui/vantage_courtyard_walkthrough
           COMMAND ${XVFB_RUN} -a -s "-screen 0 1280x800x24" bash
                   ${CMAKE_CURRENT_SOURCE_DIR}/vantage_courtyard_walkthrough_test.sh
                   $<TARGET_FILE:vantage> $<TARGET_FILE:vantage_window_check>
                   $<TARGET_FILE:vantage-site> $<TARGET_FILE:vantage-track>
                   $<TARGET_FILE:vantage-trace> ${VANTAGE_DATA_DIR}/courtyard.exr)
  set_tests_properties(gui/vantage_courtyard_walkthrough PROPERTIES
                       ENVIRONMENT "OPENCV_IO_ENABLE_OPENEXR=1" TIMEOUT 400)
  # The Site panel: the camera's field of view typed, a model added, saved.
  add_test(NAME gui/vantage_site_panel
           COMMAND ${XVFB_RUN} -a -s "-screen 0 1280x800x24" bash
                   ${CMAKE_CURRENT_SOURCE_DIR}/vantage_site_panel_test.sh $<TARGET_FILE:vantage>
                   $<TARGET_FILE:vantage_window_check>
                   ${PROJECT_SOURCE_DIR}/models/portland-rooftop.gltf)
  set_tests_properties(gui/vantage_site_panel PROPERTIES ENVIRONMENT "OPENCV_IO_ENABLE_OPENEXR=1"
                       TIMEOUT 120)
  # Trace mode: a polyline clicked along the demo's edges, snapped, saved as a model.
  add_test(NAME gui/vantage_trace
           COMMAND ${XVFB_RUN} -a -s "-screen 0 1280x800x24" bash
                   ${CMAKE_CURRENT_SOURCE_DIR}/vantage_trace_test.sh $<TARGET_FILE:vantage>
                   $<TARGET_FILE:vantage_window_check>)
  set_tests_properties(gui/vantage_trace PROPERTIES ENVIRONMENT "OPENCV_IO_ENABLE_OPENEXR=1"
                       TIMEOUT 120)
endif()
