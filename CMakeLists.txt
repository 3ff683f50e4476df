# scenelab: contextually guided semantic labelling and search for 3D point clouds.
# Header-mostly library (include/) with a compiled part (src/) for PCL io, GLPK and other heavy
# code; the `scenelab` command (src/cli/); tests, benchmarks and examples as options.
cmake_minimum_required(VERSION 3.20)
project(scenelab VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Contextually guided semantic labelling and search for 3D point clouds")

set(SCENELAB_TOP_LEVEL OFF)
if(CMAKE_CURRENT_SOURCE_DIR STREQUAL CMAKE_SOURCE_DIR)
  set(SCENELAB_TOP_LEVEL ON)
endif()

option(SCENELAB_BUILD_TESTS "Build the GoogleTest suite" ${SCENELAB_TOP_LEVEL})
option(SCENELAB_BUILD_BENCHMARKS "Build the Google Benchmark programs" ${SCENELAB_TOP_LEVEL})
option(SCENELAB_BUILD_CLI "Build the scenelab command" ON)
option(SCENELAB_WITH_OPENNI2 "Build the OpenNI2 capture adapter" OFF)
option(SCENELAB_WERROR "Treat warnings as errors in scenelab's own targets" OFF)
set(SCENELAB_SANITIZE "" CACHE STRING "Sanitizers for scenelab's own targets, e.g. address,undefined")

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(GNUInstallDirs)
include(ScenelabHelpers)
include(ScenelabDependencies)

# ---- the library --------------------------------------------------------------------------
file(GLOB_RECURSE SCENELAB_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
list(FILTER SCENELAB_SOURCES EXCLUDE REGEX "/src/cli/")
list(FILTER SCENELAB_SOURCES EXCLUDE REGEX "/src/capture/openni2")
add_library(scenelab SHARED ${SCENELAB_SOURCES})
add_library(scenelab::scenelab ALIAS scenelab)
set_target_properties(scenelab PROPERTIES
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR} EXPORT_NAME scenelab)
target_compile_features(scenelab PUBLIC cxx_std_20)
target_include_directories(scenelab PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(scenelab
  PUBLIC Eigen3::Eigen ${SCENELAB_PUBLIC_OPENCV} Boost::headers Threads::Threads
  PRIVATE ${SCENELAB_PRIVATE_LIBS})
target_include_directories(scenelab SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(scenelab PRIVATE ${PCL_DEFINITIONS_LIST})
scenelab_target_warnings(scenelab)
scenelab_target_sanitizers(scenelab)

configure_file(cmake/version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/include/scenelab/version.hpp @ONLY)

# ---- the command ----------------------------------------------------------------------------
if(SCENELAB_BUILD_CLI)
  file(GLOB SCENELAB_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/cli/*.cpp)
  add_executable(scenelab_cli ${SCENELAB_CLI_SOURCES})
  set_target_properties(scenelab_cli PROPERTIES OUTPUT_NAME scenelab
    RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
  target_link_libraries(scenelab_cli PRIVATE scenelab nlohmann_json::nlohmann_json CLI11::CLI11
                                             ${SCENELAB_PRIVATE_LIBS})
  target_include_directories(scenelab_cli SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
  scenelab_target_warnings(scenelab_cli)
  scenelab_target_sanitizers(scenelab_cli)
endif()

# ---- install and package --------------------------------------------------------------------
include(ScenelabPackage)

# ---- tests, benchmarks ----------------------------------------------------------------------
if(SCENELAB_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SCENELAB_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
