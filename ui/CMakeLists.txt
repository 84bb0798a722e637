# Dear ImGui's GLFW and OpenGL3 backends, built from the sources Debian ships with
# libimgui-dev. Linked before PkgConfig::IMGUI so these objects win over the prebuilt
# backend objects inside libimgui.a.
find_package(PkgConfig REQUIRED)
find_package(glfw3 3.3 REQUIRED)
find_package(OpenGL REQUIRED)
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)

set(IMGUI_BACKEND_DIR /usr/share/doc/libimgui-dev/examples/backends
    CACHE PATH "Dear ImGui backend sources")
add_library(imgui_backends STATIC
  ${IMGUI_BACKEND_DIR}/imgui_impl_glfw.cpp
  ${IMGUI_BACKEND_DIR}/imgui_impl_opengl3.cpp
)
target_include_directories(imgui_backends SYSTEM PUBLIC /usr/include/imgui/backends
                           ${IMGUI_BACKEND_DIR})
target_link_libraries(imgui_backends PUBLIC PkgConfig::IMGUI glfw OpenGL::GL ${CMAKE_DL_LIBS})

# The views: ImGui only (they run headless in tests/ui), over vantage_core.
add_library(vantage_ui STATIC
  actions.cpp
  actions.h
  assistant_panel.cpp
  calibration_panel.cpp
  file_browser.cpp
  file_browser.h
  held_keys.cpp
  held_keys.h
  help_window.cpp
  image_view.cpp
  image_view.h
  keys.h
  landmark_panel.cpp
  main_menu.cpp
  new_spot_dialog.cpp
  new_spot_dialog.h
  panels.h
  shortcuts.h
  site_panel.cpp
  source_choice_dialog.cpp
  source_panel.cpp
  status_bar.cpp
  trace_panel.cpp
  view_state.h
  vantage_ui.cpp
  vantage_ui.h
  verification_panel.cpp
)
target_link_libraries(vantage_ui PUBLIC vantage_core PkgConfig::IMGUI PRIVATE vantage_warnings)

# The one GL user: the frame texture, for the window.
add_library(vantage_ui_gl STATIC frame_texture.cpp frame_texture.h landmark_thumbnails.cpp
            landmark_thumbnails.h)
target_link_libraries(vantage_ui_gl PUBLIC vantage_ui imgui_backends PRIVATE vantage_warnings)
