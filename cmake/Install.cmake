# cmake --install: the core library (shaders embedded: nothing to find at run time) and its
# headers as the CMake package `cogstereo` (find_package(cogstereo) gives cogstereo::cogstereo),
# a pkg-config file, and the cogstereo command where it is built. examples/consumer is a project
# built against such a prefix (scripts/check_install.sh, a ctest).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(cogstereo_cmake_dir ${CMAKE_INSTALL_LIBDIR}/cmake/cogstereo)
# The static library's own static dependency, the embedded SPIR-V, goes with it.
install(TARGETS cogstereo cogstereo_shaders EXPORT cogstereoTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
# eval.hpp and disparity_png.hpp declare cogstereo_tools, which needs OpenCV and stays in the tree.
install(DIRECTORY include/cogstereo DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
        PATTERN "eval.hpp" EXCLUDE
        PATTERN "disparity_png.hpp" EXCLUDE)
install(EXPORT cogstereoTargets NAMESPACE cogstereo:: DESTINATION ${cogstereo_cmake_dir})
configure_package_config_file(cmake/cogstereoConfig.cmake.in ${CMAKE_BINARY_DIR}/cogstereoConfig.cmake
                              INSTALL_DESTINATION ${cogstereo_cmake_dir})
# 0.x: a minor version may change the API, so a consumer asking for 0.1 takes 0.1.y only.
write_basic_package_version_file(${CMAKE_BINARY_DIR}/cogstereoConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/cogstereoConfig.cmake ${CMAKE_BINARY_DIR}/cogstereoConfigVersion.cmake
        DESTINATION ${cogstereo_cmake_dir})
# The prefix relative to the .pc file's own folder, so that the file holds wherever --prefix puts it.
file(RELATIVE_PATH COGSTEREO_PC_PREFIX /prefix/${CMAKE_INSTALL_LIBDIR}/pkgconfig /prefix)
configure_file(cmake/cogstereo.pc.in ${CMAKE_BINARY_DIR}/cogstereo.pc @ONLY)
install(FILES ${CMAKE_BINARY_DIR}/cogstereo.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
if(TARGET cogstereo_cli)
  install(TARGETS cogstereo_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
