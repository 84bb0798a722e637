# The views without a window: a bare ImGui context (no GL backend) drives every panel.
vantage_add_test(ui panels_headless panels_headless_test.cpp)
target_link_libraries(test_ui_panels_headless PRIVATE vantage_ui)
target_include_directories(test_ui_panels_headless PRIVATE ${PROJECT_SOURCE_DIR}/tests/core)
vantage_add_test(ui held_keys held_keys_test.cpp)
target_link_libraries(test_ui_held_keys PRIVATE vantage_ui)
