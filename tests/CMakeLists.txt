# One GoogleTest program per module folder (tests/<module>/*_test.cpp -> test_<module>), run
# from the repository root so that ../shared/data/... resolves as in the docs.
find_package(GTest REQUIRED)
include(GoogleTest)

file(GLOB SCENELAB_TEST_DIRS LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir ${SCENELAB_TEST_DIRS})
  if(NOT IS_DIRECTORY ${dir})
    continue()
  endif()
  get_filename_component(module ${dir} NAME)
  file(GLOB sources CONFIGURE_DEPENDS ${dir}/*_test.cpp)
  if(NOT sources)
    continue()
  endif()
  add_executable(test_${module} ${sources})
  target_link_libraries(test_${module} PRIVATE scenelab GTest::gtest GTest::gmock GTest::gtest_main
                                               ${SCENELAB_PRIVATE_LIBS} ${SCENELAB_TEST_EXTRA_LIBS_${module}})
  target_include_directories(test_${module} SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
  target_include_directories(test_${module} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(test_${module} PRIVATE
    SCENELAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}" SCENELAB_BINARY_DIR="${PROJECT_BINARY_DIR}"
    SCENELAB_CLI="$<$<TARGET_EXISTS:scenelab_cli>:$<TARGET_FILE:scenelab_cli>>")
  if(TARGET scenelab_cli)
    add_dependencies(test_${module} scenelab_cli)
  endif()
  scenelab_target_warnings(test_${module})
  scenelab_target_sanitizers(test_${module})
  gtest_discover_tests(test_${module} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                       DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${module})
endforeach()

# The installed package and the build tree both work for a consumer project.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/package/consumer_test.cmake)
  add_test(NAME package.consumer
           COMMAND ${CMAKE_COMMAND} -DSCENELAB_BINARY_DIR=${PROJECT_BINARY_DIR}
                   -DSCENELAB_SOURCE_DIR=${PROJECT_SOURCE_DIR} -DCMAKE_BUILD_TYPE=${CMAKE_BUILD_TYPE}
                   -DSCENELAB_SANITIZE=${SCENELAB_SANITIZE}
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/package/consumer_test.cmake)
  set_tests_properties(package.consumer PROPERTIES LABELS package TIMEOUT 600)
endif()
