cmake_minimum_required(VERSION 3.25)
project(Vantage VERSION 0.1.0 LANGUAGES CXX)

option(VANTAGE_BUILD_GUI "Build the ImGui/OpenGL authoring tool (needs GLFW, OpenGL, Dear ImGui)" ON)
option(VANTAGE_WERROR "Treat compiler warnings as errors" ON)
option(VANTAGE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(VANTAGE_BUILD_BENCH "Build the Google Benchmark target vantage_bench" ON)
option(VANTAGE_FULL_DEBUG_INFO "Full debug info (-g) instead of line tables only (-g1)" OFF)
option(VANTAGE_PRECOMPILED_HEADERS
       "Precompile Eigen, OpenCV, GoogleTest and the standard headers for the libraries and tests" ON)
option(VANTAGE_BUILD_FUZZERS "Build the libFuzzer targets in tests/fuzz (clang only; scripts/fuzz.sh)" OFF)
set(VANTAGE_DATA_DIR "${PROJECT_SOURCE_DIR}/.cache/data" CACHE PATH
    "Folder with the panoramas extracted by scripts/setup.sh")

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

# gold links a test binary against the static library in about a fifth of ld.bfd's time
# (0.14 against 1.16 s); it comes with binutils, as ld.bfd does. clang's sanitizer runtime
# makes gold warn, so clang links with lld where it is installed (setup.sh --sanitize).
include(CheckLinkerFlag)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set(VANTAGE_LINKER gold)
else()
  set(VANTAGE_LINKER lld)
endif()
check_linker_flag(CXX -fuse-ld=${VANTAGE_LINKER} VANTAGE_HAVE_FAST_LINKER)
if(VANTAGE_HAVE_FAST_LINKER)
  add_link_options(-fuse-ld=${VANTAGE_LINKER})
endif()

# vantage_shared_pch(<target> <headers...>): an object library that only builds a precompiled
# header of <headers>, for targets with the same settings to take with REUSE_FROM (the caller
# gives it those settings).
function(vantage_shared_pch target)
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/${target}.cpp "// ${target}: a precompiled header only.\n")
  add_library(${target} OBJECT ${CMAKE_CURRENT_BINARY_DIR}/${target}.cpp)
  target_precompile_headers(${target} PRIVATE ${ARGN})
endfunction()

# Warnings (and sanitizers) travel on an interface target that every project target links.
add_library(vantage_warnings INTERFACE)
target_compile_options(vantage_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
                       -Wnon-virtual-dtor -Wcast-align -Wunused -Woverloaded-virtual)
if(VANTAGE_WERROR)
  target_compile_options(vantage_warnings INTERFACE -Werror)
endif()
# Line tables keep backtraces and sanitizer reports at file:line and compile in about 2/3
# of the time of full debug info (Eigen and OpenCV templates are most of the build).
if(NOT VANTAGE_FULL_DEBUG_INFO)
  target_compile_options(vantage_warnings INTERFACE $<$<CONFIG:Debug,RelWithDebInfo>:-g1>)
endif()
if(VANTAGE_SANITIZE)
  # A Debug build: tests and tools compile at -O0, the libraries at -O1 (core/CMakeLists.txt).
  target_compile_options(vantage_warnings INTERFACE -fsanitize=address,undefined
                         -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  target_link_options(vantage_warnings INTERFACE -fsanitize=address,undefined)
endif()

include(GNUInstallDirs)
# Installed tools find libvantage_runtime from where they are (bin/ -> lib/), wherever the
# prefix is; the build tree's own RPATH is CMake's default.
file(RELATIVE_PATH VANTAGE_LIB_FROM_BIN "/prefix/${CMAKE_INSTALL_BINDIR}"
     "/prefix/${CMAKE_INSTALL_LIBDIR}")
set(CMAKE_INSTALL_RPATH "$ORIGIN/${VANTAGE_LIB_FROM_BIN}")

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc imgcodecs videoio video calib3d)
find_package(nlohmann_json 3.2 REQUIRED)
find_package(TinyGLTF REQUIRED)
find_package(Threads REQUIRED)

# The layers of core/, lowest first (docs/conventions.md, "Layers"): a file includes only
# its own layer and those before it. The field runtime's library (vantage_runtime) is the
# first of them, vantage_core the rest.
set(VANTAGE_RUNTIME_LAYERS util math sensor vision runtime io site field capi)
set(VANTAGE_CORE_LAYERS ${VANTAGE_RUNTIME_LAYERS} sim calibration replay authoring)

add_subdirectory(core)
if(VANTAGE_BUILD_GUI)
  add_subdirectory(ui)
endif()
add_subdirectory(app)
if(VANTAGE_BUILD_BENCH)
  add_subdirectory(bench)
endif()

include(cmake/install.cmake)

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
if(VANTAGE_BUILD_FUZZERS)
  add_subdirectory(tests/fuzz)
endif()
