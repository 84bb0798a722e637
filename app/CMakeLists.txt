# Command-line tools link vantage_core only; the GUI links vantage_ui.
add_executable(vantage-demo vantage_demo.cpp)
target_link_libraries(vantage-demo PRIVATE vantage_core vantage_warnings)
