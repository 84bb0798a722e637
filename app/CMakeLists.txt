# Command-line tools link vantage_core only; the GUI links vantage_ui.
find_package(CLI11 REQUIRED)
add_executable(vantage-demo vantage_demo.cpp)
target_link_libraries(vantage-demo PRIVATE vantage_core vantage_warnings CLI11::CLI11)
target_compile_definitions(vantage-demo PRIVATE VANTAGE_DATA_DIR="${VANTAGE_DATA_DIR}")
add_executable(vantage-sim vantage_sim.cpp cli_common.h)
target_link_libraries(vantage-sim PRIVATE vantage_core vantage_warnings CLI11::CLI11)
add_executable(vantage-site vantage_site.cpp)
target_link_libraries(vantage-site PRIVATE vantage_core vantage_warnings CLI11::CLI11)

# The authoring tool (a window: GLFW, OpenGL 3.3 core, Dear ImGui).
if(VANTAGE_BUILD_GUI)
  add_executable(vantage vantage.cpp)
  # The backends first, so their objects win over those inside libimgui.a.
  target_link_libraries(vantage PRIVATE imgui_backends vantage_ui_gl vantage_ui vantage_core
                        vantage_warnings CLI11::CLI11)
  target_compile_definitions(vantage PRIVATE VANTAGE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
add_executable(vantage-sensor-send vantage_sensor_send.cpp)
target_link_libraries(vantage-sensor-send PRIVATE vantage_core vantage_warnings CLI11::CLI11)
add_executable(vantage-trace vantage_trace.cpp)
target_link_libraries(vantage-trace PRIVATE vantage_core vantage_warnings CLI11::CLI11)
add_executable(vantage-track vantage_track.cpp cli_common.h)
target_link_libraries(vantage-track PRIVATE vantage_core vantage_warnings CLI11::CLI11)
add_executable(vantage-run vantage_run.cpp)
target_link_libraries(vantage-run PRIVATE vantage_runtime vantage_warnings CLI11::CLI11)

# The tools share one precompiled header (CLI11, nlohmann-json and the libraries' headers),
# built by an object library with their settings.
if(VANTAGE_PRECOMPILED_HEADERS)
  vantage_shared_pch(vantage_tool_pch <CLI/CLI.hpp> <nlohmann/json.hpp> ${VANTAGE_PCH_HEADERS})
  target_link_libraries(vantage_tool_pch PRIVATE vantage_core vantage_warnings CLI11::CLI11)
  foreach(tool vantage-run vantage-track vantage-site vantage-sim vantage-sensor-send
          vantage-trace vantage-demo)
    target_precompile_headers(${tool} REUSE_FROM vantage_tool_pch)
  endforeach()
endif()

# Installed with the runtime library (cmake/install.cmake); they find it through their RPATH.
set(VANTAGE_TOOLS vantage-run vantage-track vantage-site vantage-sim vantage-sensor-send
    vantage-trace vantage-demo)
if(VANTAGE_BUILD_GUI)
  list(APPEND VANTAGE_TOOLS vantage)
endif()
install(TARGETS ${VANTAGE_TOOLS} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
