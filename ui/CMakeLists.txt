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

# The UI layer: ImGui/OpenGL views over vantage_core. Its views arrive with the
# authoring tool; until then it carries the layer's dependencies.
add_library(vantage_ui INTERFACE)
target_link_libraries(vantage_ui INTERFACE vantage_core imgui_backends)
