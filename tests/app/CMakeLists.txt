# The command-line tools, run as a user runs them.
vantage_add_test(app vantage_sim vantage_sim_test.cpp)
target_compile_definitions(test_app_vantage_sim PRIVATE
  VANTAGE_SIM_EXE="$<TARGET_FILE:vantage-sim>")
add_dependencies(test_app_vantage_sim vantage-sim)
vantage_add_test(app vantage_site vantage_site_test.cpp)
target_compile_definitions(test_app_vantage_site PRIVATE
  VANTAGE_SITE_EXE="$<TARGET_FILE:vantage-site>" VANTAGE_SIM_EXE="$<TARGET_FILE:vantage-sim>")
add_dependencies(test_app_vantage_site vantage-site vantage-sim)
vantage_split_test(app/vantage_site theta_sv "VantageSiteEstimateThetaSVTest.*")
vantage_add_test(app vantage_trace vantage_trace_test.cpp)
target_compile_definitions(test_app_vantage_trace PRIVATE
  VANTAGE_TRACE_EXE="$<TARGET_FILE:vantage-trace>")
add_dependencies(test_app_vantage_trace vantage-trace)
vantage_add_test(app vantage_track vantage_track_test.cpp)
target_compile_definitions(test_app_vantage_track PRIVATE
  VANTAGE_TRACK_EXE="$<TARGET_FILE:vantage-track>" VANTAGE_SITE_EXE="$<TARGET_FILE:vantage-site>"
  VANTAGE_SIM_EXE="$<TARGET_FILE:vantage-sim>")
add_dependencies(test_app_vantage_track vantage-track vantage-site vantage-sim)
vantage_add_test(app vantage_sensor_send vantage_sensor_send_test.cpp)
target_compile_definitions(test_app_vantage_sensor_send PRIVATE
  VANTAGE_SENSOR_SEND_EXE="$<TARGET_FILE:vantage-sensor-send>")
add_dependencies(test_app_vantage_sensor_send vantage-sensor-send)
vantage_add_test(app vantage_run vantage_run_test.cpp cli_process.h)
target_compile_definitions(test_app_vantage_run PRIVATE
  VANTAGE_RUN_EXE="$<TARGET_FILE:vantage-run>" VANTAGE_TRACK_EXE="$<TARGET_FILE:vantage-track>"
  VANTAGE_SITE_EXE="$<TARGET_FILE:vantage-site>" VANTAGE_SIM_EXE="$<TARGET_FILE:vantage-sim>"
  VANTAGE_SENSOR_SEND_EXE="$<TARGET_FILE:vantage-sensor-send>")
add_dependencies(test_app_vantage_run vantage-run vantage-track vantage-site vantage-sim
                 vantage-sensor-send)
vantage_add_test(app vantage_run_faults vantage_run_faults_test.cpp cli_process.h)
target_compile_definitions(test_app_vantage_run_faults PRIVATE
  VANTAGE_RUN_EXE="$<TARGET_FILE:vantage-run>")
add_dependencies(test_app_vantage_run_faults vantage-run)
set_tests_properties(app/vantage_site app/vantage_site_theta_sv app/vantage_track app/vantage_run
                     PROPERTIES COST ${VANTAGE_SLOW_TEST_COST})
