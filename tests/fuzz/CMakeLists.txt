# libFuzzer targets: configure with CXX=clang++ and -DVOXEL_FUZZ=ON, then build vdb_import_fuzz and
# native_volume_fuzz. The parsers' sources are compiled into each target (not linked from voxel_io) so
# that libFuzzer's coverage instrumentation and the sanitizers reach them. Running them: docs/vdb-import.md.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "VOXEL_FUZZ needs clang: configure with CXX=clang++")
endif()

set(fuzz_flags -fsanitize=fuzzer,address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)

add_executable(native_volume_fuzz native_volume_fuzz.cpp ${CMAKE_SOURCE_DIR}/engine/io/native_volume.cpp)
target_include_directories(native_volume_fuzz PRIVATE ${CMAKE_SOURCE_DIR} ${CMAKE_SOURCE_DIR}/engine)
target_compile_options(native_volume_fuzz PRIVATE ${fuzz_flags})
target_link_options(native_volume_fuzz PRIVATE ${fuzz_flags})
target_link_libraries(native_volume_fuzz PRIVATE voxel_grid ${ZSTD_STATIC})

if(VOXEL_WITH_OPENVDB)
  add_executable(vdb_import_fuzz vdb_import_fuzz.cpp
    ${CMAKE_SOURCE_DIR}/engine/io/vdb_import.cpp
    ${CMAKE_SOURCE_DIR}/engine/io/vdb_layout.cpp
    ${CMAKE_SOURCE_DIR}/engine/io/vdb_convert.cpp)
  target_include_directories(vdb_import_fuzz PRIVATE ${CMAKE_SOURCE_DIR} ${CMAKE_SOURCE_DIR}/engine)
  target_compile_definitions(vdb_import_fuzz PRIVATE VOXEL_WITH_OPENVDB=1)
  target_compile_options(vdb_import_fuzz PRIVATE ${fuzz_flags})
  target_link_options(vdb_import_fuzz PRIVATE ${fuzz_flags})
  target_link_libraries(vdb_import_fuzz PRIVATE voxel_grid ${OPENVDB_LIBRARY} ${TBB_LIBRARY} ${IMATH_LIBRARY}
    ${BLOSC_LIBRARY} Threads::Threads)
endif()
