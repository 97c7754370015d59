# A program outside the engine's source tree, built against the installed package:
#   cmake -S examples/headless -B build-example -DCMAKE_PREFIX_PATH=<install prefix>
cmake_minimum_required(VERSION 3.25)
project(voxel_headless_example LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(VoxelEngine 0.2 REQUIRED)
add_executable(headless_example main.cpp)
target_link_libraries(headless_example PRIVATE VoxelEngine::engine)

# The game's own tests on the engine's GoogleTest support, where GoogleTest is installed.
find_package(GTest QUIET)
if(GTest_FOUND AND TARGET VoxelEngine::testing)
  enable_testing()
  add_executable(example_tests example_test.cpp)
  target_link_libraries(example_tests PRIVATE VoxelEngine::testing GTest::gtest_main)
  add_test(NAME example_tests COMMAND example_tests)
endif()
