# Build-time GLSL -> SPIR-V: each shaders/*.comp (and *.vert) becomes a generated header holding a
# uint32_t array (shaders/NAME_comp.h, NAME_vert.h), so binaries embed their shaders and run from any
# folder. Includes are tracked through depfiles.
file(GLOB VOXEL_SHADER_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/shaders/*.comp ${CMAKE_SOURCE_DIR}/shaders/*.vert)
set(VOXEL_SHADER_OUT ${CMAKE_BINARY_DIR}/generated/shaders)
file(MAKE_DIRECTORY ${VOXEL_SHADER_OUT})
set(VOXEL_SHADER_HEADERS)
foreach(src ${VOXEL_SHADER_SOURCES})
  get_filename_component(stem ${src} NAME_WE)
  get_filename_component(kind ${src} LAST_EXT)
  string(SUBSTRING ${kind} 1 -1 kind)
  set(out ${VOXEL_SHADER_OUT}/${stem}_${kind}.h)
  add_custom_command(
    OUTPUT ${out}
    COMMAND ${GLSLANG_VALIDATOR} -V --target-env vulkan1.2 -Os
            -I${CMAKE_SOURCE_DIR}/shaders -I${CMAKE_SOURCE_DIR}/shaders/shared
            --vn spirv_${stem} --depfile ${out}.d -o ${out} ${src}
    DEPENDS ${src}
    DEPFILE ${out}.d
    COMMENT "GLSL ${stem}.${kind} -> SPIR-V"
    VERBATIM)
  list(APPEND VOXEL_SHADER_HEADERS ${out})
endforeach()
add_custom_target(voxel_shader_headers DEPENDS ${VOXEL_SHADER_HEADERS})
add_library(voxel_shaders INTERFACE)
add_dependencies(voxel_shaders voxel_shader_headers)
target_include_directories(voxel_shaders INTERFACE $<BUILD_INTERFACE:${CMAKE_BINARY_DIR}/generated> $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}/shaders/shared>)
