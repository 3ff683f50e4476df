# Install rules and the CMake package: find_package(scenelab CONFIG) from an install prefix
# (install(EXPORT)) or from the build tree (export()).
include(CMakePackageConfigHelpers)
set(SCENELAB_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/scenelab)

install(TARGETS scenelab EXPORT scenelabTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY include/scenelab DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/include/scenelab/version.hpp
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/scenelab)
if(SCENELAB_BUILD_CLI)
  install(TARGETS scenelab_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()

install(EXPORT scenelabTargets NAMESPACE scenelab:: DESTINATION ${SCENELAB_CMAKE_DIR})
export(EXPORT scenelabTargets NAMESPACE scenelab::
       FILE ${CMAKE_CURRENT_BINARY_DIR}/scenelabTargets.cmake)

configure_package_config_file(cmake/scenelabConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/scenelabConfig.cmake INSTALL_DESTINATION ${SCENELAB_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/scenelabConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/scenelabConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/scenelabConfigVersion.cmake
        DESTINATION ${SCENELAB_CMAKE_DIR})
