find_package(GTest REQUIRED)

# vantage_test_settings(<target>): what every test binary compiles and links with.
function(vantage_test_settings target)
  target_link_libraries(${target} PRIVATE vantage_core vantage_warnings GTest::gtest_main
                        GTest::gmock)
  target_compile_definitions(${target} PRIVATE
    VANTAGE_DATA_DIR="${VANTAGE_DATA_DIR}"
    VANTAGE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  # Test code itself does little work (the library does, optimised); -Og compiles it in
  # about 2/3 of the time of -O2. The sanitizer build compiles it at -O0 (core/CMakeLists.txt).
  if(NOT VANTAGE_SANITIZE)
    target_compile_options(${target} PRIVATE $<$<CONFIG:Release,RelWithDebInfo>:-Og>)
  else()
    # Tests that repeat one measurement over several seeds run one of them here
    # (tests/core/test_seeds.h): the same code paths, at a tenth of the speed.
    target_compile_definitions(${target} PRIVATE VANTAGE_SANITIZED_BUILD=1)
  endif()
endfunction()

# The tests share one precompiled header (GoogleTest, Eigen, OpenCV and the standard
# headers: half of a typical test file's compile), built once by an object library with the
# tests' settings; the precompiled header is only valid for files compiled with the same.
if(VANTAGE_PRECOMPILED_HEADERS)
  vantage_shared_pch(vantage_test_pch <gtest/gtest.h> <gmock/gmock.h> ${VANTAGE_PCH_HEADERS})
  vantage_test_settings(vantage_test_pch)
endif()

# vantage_add_test(<layer> <name> <sources...>): one GoogleTest binary per unit, registered
# as "<layer>/<name>" so `ctest -R core/` selects a layer.
function(vantage_add_test layer name)
  string(REPLACE "/" "_" target "test_${layer}_${name}")
  add_executable(${target} ${ARGN})
  vantage_test_settings(${target})
  if(VANTAGE_PRECOMPILED_HEADERS)
    target_precompile_headers(${target} REUSE_FROM vantage_test_pch)
  endif()
  add_test(NAME ${layer}/${name} COMMAND ${target})
  set_tests_properties(${layer}/${name} PROPERTIES ENVIRONMENT "OPENCV_IO_ENABLE_OPENEXR=1")
endfunction()

# vantage_test_optimized(<layer>/<name>...): tests that synthesise their images pixel by pixel
# in the test itself compile at -O1 in the sanitizer build too, where test code is otherwise
# -O0 (core/CMakeLists.txt): at -O0 edge_refinement ran past its 1500 s timeout (84-126 s at
# -O1), great_circle_edge and trace_editor took 148 and 168 s.
function(vantage_test_optimized)
  if(VANTAGE_SANITIZE)
    foreach(test IN LISTS ARGN)
      string(REPLACE "/" "_" target "test_${test}")
      target_compile_options(${target} PRIVATE -O1)
      # The shared precompiled header is -O0's: clang refuses it at another level.
      set_target_properties(${target} PROPERTIES DISABLE_PRECOMPILE_HEADERS ON)
    endforeach()
  endif()
endfunction()

# The slowest tests (a minute or more under the sanitizers) get VANTAGE_SLOW_TEST_COST, so
# that they start first and none is left running alone at the end of `ctest -j 2`. A fresh
# clone has no timings of its own yet (CTestCostData.txt); once it has, CTest orders by them.
set(VANTAGE_SLOW_TEST_COST 1000)

# vantage_split_test(<layer>/<name> <part> <gtest filter>): runs part of a registered test
# binary as its own CTest test, and the first one without that part, so that two of its slow
# cases can run side by side.
function(vantage_split_test test part filter)
  get_test_property(${test} ENVIRONMENT environment)
  string(REPLACE "/" "_" target "test_${test}")
  add_test(NAME ${test}_${part} COMMAND ${target} --gtest_filter=${filter})
  set_property(TEST ${test} APPEND PROPERTY ENVIRONMENT "GTEST_FILTER=-${filter}")
  set_tests_properties(${test}_${part} PROPERTIES ENVIRONMENT "${environment}")
endfunction()

add_subdirectory(core)
add_subdirectory(app)
if(VANTAGE_BUILD_GUI)
  add_subdirectory(ui)
  add_subdirectory(gui)
endif()
