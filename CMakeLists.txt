# Voxel engine: one project, a library per domain folder with one-way dependencies (below), the
# public API on top, the voxel command line, the tests and an installable CMake package.
cmake_minimum_required(VERSION 3.25)
project(voxel_engine VERSION 0.2.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "" FORCE)
endif()

option(VOXEL_BUILD_TESTS "Build the GoogleTest suite" ON)
option(VOXEL_BUILD_GAME "Build the GLFW sandbox game" ON)
option(VOXEL_WITH_OPENVDB "Build OpenVDB import (off for the portable benchmark build)" ON)
option(VOXEL_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(VOXEL_PORTABLE "Link libgcc/libstdc++ statically so the binary needs only the Vulkan loader" OFF)
option(VOXEL_FUZZ "Build libFuzzer targets (needs clang)" OFF)

add_compile_options(-Wall -Wextra -Wpedantic -Werror -Wno-missing-field-initializers)
if(VOXEL_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(VOXEL_PORTABLE)
  add_link_options(-static-libgcc -static-libstdc++)
endif()

find_package(Vulkan REQUIRED)
find_package(Threads REQUIRED)
find_program(GLSLANG_VALIDATOR glslangValidator REQUIRED)

include(cmake/Shaders.cmake)

include(GNUInstallDirs)

# Every domain folder of engine/ is one static library of the same name (files picked up by glob,
# so a new source file needs no CMake edit). A library sees only its own folder and those of the
# libraries it links: its include root, in the build tree, holds a link to its folder alone, and
# linking passes the roots on, so an include across the layers fails to build. All of them see the
# public headers (include/), through voxel_core.
#   core <- gpu <- grid <- world <- render, edit;  grid <- io;  api (voxel::Engine) on top of all.
function(voxel_library name folder)
  set(root ${CMAKE_BINARY_DIR}/layers/${folder})
  file(MAKE_DIRECTORY ${root})
  file(CREATE_LINK ${CMAKE_SOURCE_DIR}/engine/${folder} ${root}/${folder} SYMBOLIC)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/engine/${folder}/*.cpp)
  list(FILTER sources EXCLUDE REGEX ".*/vdb_[^/]*\\.cpp$") # io's OpenVDB part, added below where present
  add_library(${name} STATIC ${sources})
  target_include_directories(${name} PUBLIC $<BUILD_INTERFACE:${root}>)
  target_link_libraries(${name} PUBLIC ${ARGN})
  set_target_properties(${name} PROPERTIES EXPORT_NAME ${folder})
endfunction()

voxel_library(voxel_core core Threads::Threads)
target_include_directories(voxel_core PUBLIC $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
voxel_library(voxel_gpu gpu voxel_core Vulkan::Vulkan)
voxel_library(voxel_grid grid voxel_core)
voxel_library(voxel_world world voxel_grid voxel_gpu voxel_shaders)
voxel_library(voxel_render render voxel_world)
voxel_library(voxel_edit edit voxel_world)

# io: scene, image and native files always; OpenVDB import only where the library is present.
voxel_library(voxel_io io voxel_grid)
target_include_directories(voxel_io SYSTEM PRIVATE /usr/include/stb)
find_library(ZSTD_STATIC libzstd.a REQUIRED)
target_link_libraries(voxel_io PRIVATE ${ZSTD_STATIC})
if(VOXEL_WITH_OPENVDB)
  # Debian's FindOpenVDB.cmake insists on Boost headers the library does not need; link directly.
  find_library(OPENVDB_LIBRARY openvdb REQUIRED)
  find_library(TBB_LIBRARY tbb REQUIRED)
  find_library(IMATH_LIBRARY NAMES Imath-3_1 Imath REQUIRED)
  find_library(BLOSC_LIBRARY blosc REQUIRED)
  file(GLOB vdb_sources CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/engine/io/vdb_*.cpp)
  target_sources(voxel_io PRIVATE ${vdb_sources})
  target_link_libraries(voxel_io PRIVATE ${OPENVDB_LIBRARY} ${TBB_LIBRARY} ${IMATH_LIBRARY} ${BLOSC_LIBRARY})
  target_compile_definitions(voxel_io PUBLIC VOXEL_WITH_OPENVDB=1)
else()
  file(GLOB vdb_stub CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/engine/io/novdb/*.cpp)
  target_sources(voxel_io PRIVATE ${vdb_stub})
endif()

# The public API (include/voxel/): voxel::Engine over everything below, exported as VoxelEngine::engine.
voxel_library(voxel_engine api voxel_io voxel_render voxel_edit)
target_compile_definitions(voxel_engine PRIVATE VOXEL_VERSION_MAJOR=${PROJECT_VERSION_MAJOR} VOXEL_VERSION_MINOR=${PROJECT_VERSION_MINOR}
                                               VOXEL_VERSION_PATCH=${PROJECT_VERSION_PATCH})
set_target_properties(voxel_engine PROPERTIES EXPORT_NAME engine)

file(GLOB tool_sources CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tools/*.cpp)
add_executable(voxel ${tool_sources})
target_include_directories(voxel PRIVATE ${CMAKE_SOURCE_DIR})
target_link_libraries(voxel PRIVATE voxel_engine)

# The sandbox game (game/, the voxel-sandbox binary): a client of the public API only.
if(VOXEL_BUILD_GAME)
  find_library(GLFW_LIBRARY glfw REQUIRED)
  file(GLOB game_sources CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/game/*.cpp)
  add_executable(voxel_sandbox ${game_sources})
  set_target_properties(voxel_sandbox PROPERTIES OUTPUT_NAME voxel-sandbox)
  target_include_directories(voxel_sandbox PRIVATE ${CMAKE_SOURCE_DIR})
  target_link_libraries(voxel_sandbox PRIVATE voxel_engine ${GLFW_LIBRARY})
  install(TARGETS voxel_sandbox RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()

if(VOXEL_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  file(GLOB test_sources CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/*.cpp)
  # GoogleTest support for games' own suites (include/voxel/testing.h), exported as VoxelEngine::testing.
  voxel_library(voxel_testing testing voxel_engine GTest::gtest)
  add_executable(voxel_tests ${test_sources})
  target_include_directories(voxel_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests)
  target_link_libraries(voxel_tests PRIVATE voxel_testing GTest::gtest_main)
  # Presentation is tested in a real window (tests/present_test.cpp).
  find_library(GLFW_LIBRARY glfw REQUIRED)
  if(TARGET voxel_sandbox)
    target_compile_definitions(voxel_tests PRIVATE VOXEL_SANDBOX_PATH="$<TARGET_FILE:voxel_sandbox>")
  endif()
  target_link_libraries(voxel_tests PRIVATE ${GLFW_LIBRARY})
  target_compile_definitions(voxel_tests PRIVATE
    VOXEL_TEST_DATA_DIR="${CMAKE_SOURCE_DIR}/tests/data"
    VOXEL_TOOL_PATH="$<TARGET_FILE:voxel>")
  include(GoogleTest)
  gtest_discover_tests(voxel_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endif()

# The package: public headers, the libraries, the voxel binary and a CMake config with its version
# (find_package(VoxelEngine 0.2) takes any 0.2.x, CHANGELOG.md).
install(TARGETS voxel_core voxel_gpu voxel_grid voxel_world voxel_render voxel_edit voxel_io voxel_engine voxel_shaders
        EXPORT VoxelEngineTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS voxel RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/voxel DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT VoxelEngineTargets NAMESPACE VoxelEngine:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/VoxelEngine)
if(TARGET voxel_testing)
  install(TARGETS voxel_testing EXPORT VoxelEngineTestingTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(EXPORT VoxelEngineTestingTargets NAMESPACE VoxelEngine:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/VoxelEngine)
endif()
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/VoxelEngineConfig.cmake.in ${CMAKE_BINARY_DIR}/VoxelEngineConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/VoxelEngine)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/VoxelEngineConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/VoxelEngineConfig.cmake ${CMAKE_BINARY_DIR}/VoxelEngineConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/VoxelEngine)

# API reference (docs/api/html) from the public headers.
find_package(Doxygen QUIET)
if(DOXYGEN_FOUND)
  set(DOXYGEN_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/docs/api)
  set(DOXYGEN_EXTRACT_ALL YES)
  set(DOXYGEN_JAVADOC_AUTOBRIEF YES)
  set(DOXYGEN_GENERATE_LATEX NO)
  set(DOXYGEN_PROJECT_NAME "Voxel engine")
  set(DOXYGEN_USE_MDFILE_AS_MAINPAGE ${CMAKE_SOURCE_DIR}/docs/getting-started.md)
  doxygen_add_docs(docs ${CMAKE_SOURCE_DIR}/include/voxel ${CMAKE_SOURCE_DIR}/docs/getting-started.md COMMENT "API reference")
endif()

if(VOXEL_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
