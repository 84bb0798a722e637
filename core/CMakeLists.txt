# vantage_core: the library every executable shares. No GLFW, ImGui or OpenGL here
# (tests/core/no_gui_includes checks it).
add_library(vantage_core STATIC
  camera.cpp
  camera.h
  rotation.cpp
  rotation.h
  sensor_calibration.cpp
  sensor_calibration.h
)
target_include_directories(vantage_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(vantage_core
  PUBLIC Eigen3::Eigen opencv_core opencv_imgproc opencv_imgcodecs opencv_videoio
         nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE vantage_warnings opencv_calib3d TinyGLTF::TinyGLTF)
