# What `cmake --install` puts in the prefix (docs/field-runtime.md, "The library"): the
# runtime library and its headers, a CMake package (find_package(Vantage) -> Vantage::runtime),
# a pkg-config file (vantage-runtime.pc) and the command-line tools (app/CMakeLists.txt).
include(CMakePackageConfigHelpers)

install(TARGETS vantage_runtime EXPORT VantageTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# The headers of the runtime's layers, under include/vantage/ so that "core/..." includes
# read as they do in this tree.
foreach(layer IN LISTS VANTAGE_RUNTIME_LAYERS)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/core/${layer}/
          DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/vantage/core/${layer}
          FILES_MATCHING PATTERN "*.h")
endforeach()

set(VANTAGE_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/Vantage)
install(EXPORT VantageTargets NAMESPACE Vantage:: DESTINATION ${VANTAGE_CMAKE_DIR}
        FILE VantageTargets.cmake)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/VantageConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/VantageConfig.cmake
                              INSTALL_DESTINATION ${VANTAGE_CMAKE_DIR})
# 0.x: a minor version may break the interface.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/VantageConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/VantageConfig.cmake
              ${PROJECT_BINARY_DIR}/VantageConfigVersion.cmake
        DESTINATION ${VANTAGE_CMAKE_DIR})

# pkg-config: the prefix found from the .pc file's own place, so the install can move.
file(RELATIVE_PATH VANTAGE_PC_TO_PREFIX "/prefix/${CMAKE_INSTALL_LIBDIR}/pkgconfig" "/prefix")
configure_file(${PROJECT_SOURCE_DIR}/cmake/vantage-runtime.pc.in
               ${PROJECT_BINARY_DIR}/vantage-runtime.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/vantage-runtime.pc
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
