# A tiny project that uses scenelab the way a user would: find_package(scenelab CONFIG).
cmake_minimum_required(VERSION 3.20)
project(scenelab_consumer CXX)
find_package(scenelab CONFIG REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE scenelab::scenelab)
