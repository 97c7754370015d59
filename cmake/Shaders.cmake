# Build-time GLSL -> SPIR-V: each shaders/*.comp becomes a generated header holding a uint32_t array,
# so binaries embed their shaders and run from any folder. Includes are tracked through depfiles.
file(GLOB VOXEL_SHADER_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/shaders/*.comp)
set(VOXEL_SHADER_OUT ${CMAKE_BINARY_DIR}/generated/shaders)
file(MAKE_DIRECTORY ${VOXEL_SHADER_OUT})
set(VOXEL_SHADER_HEADERS)
foreach(src ${VOXEL_SHADER_SOURCES})
  get_filename_component(stem ${src} NAME_WE)
  set(out ${VOXEL_SHADER_OUT}/${stem}_comp.h)
  add_custom_command(
    OUTPUT ${out}
    COMMAND ${GLSLANG_VALIDATOR} -V --target-env vulkan1.2 -Os
            -I${CMAKE_SOURCE_DIR}/shaders -I${CMAKE_SOURCE_DIR}/shaders/shared
            --vn spirv_${stem} --depfile ${out}.d -o ${out} ${src}
    DEPENDS ${src}
    DEPFILE ${out}.d
    COMMENT "GLSL ${stem}.comp -> SPIR-V"
    VERBATIM)
  list(APPEND VOXEL_SHADER_HEADERS ${out})
endforeach()
add_custom_target(voxel_shader_headers DEPENDS ${VOXEL_SHADER_HEADERS})
add_library(voxel_shaders INTERFACE)
add_dependencies(voxel_shaders voxel_shader_headers)
target_include_directories(voxel_shaders INTERFACE ${CMAKE_BINARY_DIR}/generated ${CMAKE_SOURCE_DIR}/shaders/shared)
