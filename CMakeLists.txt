# Voxel engine: one project, libraries per domain folder (one-way dependencies:
# core <- gpu <- voxel <- render/edit/physics <- io <- tools/game/tests).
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

# Every domain folder is one static library of the same name; files are picked up by glob so a new
# source file needs no CMake edit.
function(voxel_library name folder)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/engine/${folder}/*.cpp)
  if(sources)
    add_library(${name} STATIC ${sources})
    target_include_directories(${name} PUBLIC ${CMAKE_SOURCE_DIR} ${CMAKE_SOURCE_DIR}/engine)
    target_link_libraries(${name} PUBLIC ${ARGN})
  else() # a domain folder whose code has not landed yet: headers only
    add_library(${name} INTERFACE)
    target_include_directories(${name} INTERFACE ${CMAKE_SOURCE_DIR} ${CMAKE_SOURCE_DIR}/engine)
    target_link_libraries(${name} INTERFACE ${ARGN})
  endif()
endfunction()

voxel_library(voxel_core core Threads::Threads)
target_include_directories(voxel_core PUBLIC ${CMAKE_SOURCE_DIR}/include)
target_include_directories(voxel_core SYSTEM PUBLIC /usr/include/stb)
voxel_library(voxel_gpu gpu voxel_core Vulkan::Vulkan)
voxel_library(voxel_grid voxel voxel_core)
voxel_library(voxel_render render voxel_grid voxel_gpu voxel_shaders)
voxel_library(voxel_edit edit voxel_render)
voxel_library(voxel_physics physics voxel_grid)

# io: scene and image files always; OpenVDB import only where the library is present.
file(GLOB io_sources CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/engine/io/*.cpp)
list(FILTER io_sources EXCLUDE REGEX ".*/vdb_[^/]*\\.cpp$")
add_library(voxel_io STATIC ${io_sources})
target_include_directories(voxel_io PUBLIC ${CMAKE_SOURCE_DIR} ${CMAKE_SOURCE_DIR}/engine)
target_link_libraries(voxel_io PUBLIC voxel_grid voxel_edit voxel_physics)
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

# The public API (include/voxel/): voxel::Engine over everything below.
voxel_library(voxel_engine api voxel_io voxel_render voxel_edit voxel_physics)
target_compile_definitions(voxel_engine PRIVATE VOXEL_VERSION_MAJOR=${PROJECT_VERSION_MAJOR} VOXEL_VERSION_MINOR=${PROJECT_VERSION_MINOR}
                                               VOXEL_VERSION_PATCH=${PROJECT_VERSION_PATCH})

file(GLOB tool_sources CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tools/*.cpp)
add_executable(voxel ${tool_sources})
target_link_libraries(voxel PRIVATE voxel_engine)

if(VOXEL_BUILD_GAME)
  find_library(GLFW_LIBRARY glfw)
  if(GLFW_LIBRARY)
    file(GLOB game_sources CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/game/*.cpp)
    if(game_sources)
      add_executable(voxel_sandbox ${game_sources})
      target_link_libraries(voxel_sandbox PRIVATE voxel_io voxel_render voxel_edit voxel_physics ${GLFW_LIBRARY})
    endif()
  endif()
endif()

if(VOXEL_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  file(GLOB test_sources CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/*.cpp)
  add_executable(voxel_tests ${test_sources})
  target_link_libraries(voxel_tests PRIVATE voxel_engine GTest::gtest GTest::gtest_main)
  target_compile_definitions(voxel_tests PRIVATE
    VOXEL_TEST_DATA_DIR="${CMAKE_SOURCE_DIR}/tests/data"
    VOXEL_TOOL_PATH="$<TARGET_FILE:voxel>")
  include(GoogleTest)
  gtest_discover_tests(voxel_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endif()

if(VOXEL_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
