# Command-line tools link vantage_core only; the GUI links vantage_ui.
find_package(CLI11 REQUIRED)
add_executable(vantage-demo vantage_demo.cpp)
target_link_libraries(vantage-demo PRIVATE vantage_core vantage_warnings CLI11::CLI11)
target_compile_definitions(vantage-demo PRIVATE VANTAGE_DATA_DIR="${VANTAGE_DATA_DIR}")
add_executable(vantage-sim vantage_sim.cpp)
target_link_libraries(vantage-sim PRIVATE vantage_core vantage_warnings CLI11::CLI11)
add_executable(vantage-site vantage_site.cpp)
target_link_libraries(vantage-site PRIVATE vantage_core vantage_warnings CLI11::CLI11)
