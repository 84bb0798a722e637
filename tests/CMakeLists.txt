find_package(GTest REQUIRED)

# vantage_add_test(<layer> <name> <sources...>): one GoogleTest binary per unit, registered
# as "<layer>/<name>" so `ctest -R core/` selects a layer.
function(vantage_add_test layer name)
  string(REPLACE "/" "_" target "test_${layer}_${name}")
  add_executable(${target} ${ARGN})
  target_link_libraries(${target} PRIVATE vantage_core vantage_warnings GTest::gtest_main
                        GTest::gmock)
  target_compile_definitions(${target} PRIVATE
    VANTAGE_DATA_DIR="${VANTAGE_DATA_DIR}"
    VANTAGE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_test(NAME ${layer}/${name} COMMAND ${target})
  set_tests_properties(${layer}/${name} PROPERTIES ENVIRONMENT "OPENCV_IO_ENABLE_OPENEXR=1")
endfunction()

add_subdirectory(core)
add_subdirectory(app)
if(VANTAGE_BUILD_GUI)
  add_subdirectory(ui)
  add_subdirectory(gui)
endif()
