/* Lets one header declare structs for both C++ and GLSL: in C++ the GLSL vector names map to glm
 * inside namespace voxel::gpu (VOXEL_SHARED_BEGIN / VOXEL_SHARED_END); in GLSL both macros vanish. */
#ifndef VOXEL_SHARED_PRELUDE_H
#define VOXEL_SHARED_PRELUDE_H
#ifdef __cplusplus
#include <cstdint>
#include <glm/glm.hpp>
#define VOXEL_SHARED_BEGIN \
    namespace voxel::gpu { \
    using vec4 = glm::vec4; \
    using ivec4 = glm::ivec4; \
    using uvec4 = glm::uvec4; \
    using uint = uint32_t;
#define VOXEL_SHARED_END }
#else
#define VOXEL_SHARED_BEGIN
#define VOXEL_SHARED_END
#endif
#endif
