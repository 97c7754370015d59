// The frame's main pass: one invocation per pixel traces the primary ray through the count octree and
// the voxel image, then sun shadow rays and mirror bounces. Writes colour, depth (ray distance to the
// first solid voxel, +inf on a miss) and the iteration count (heat map).
#version 450
#extension GL_GOOGLE_include_directive : require
#include "voxel_types.h"

layout(local_size_x = RAYCAST_GROUP_X, local_size_y = RAYCAST_GROUP_Y) in;

layout(set = 0, binding = 0, r8ui) uniform readonly uimage3D worldVolume;
layout(std430, set = 0, binding = 1) readonly buffer OctreeCounts { uint octreeCounts[]; };
layout(std140, set = 0, binding = 2) uniform Params { RenderParams params; };
layout(std430, set = 0, binding = 3) readonly buffer PaletteBuffer { vec4 palette[256]; }; // rgb, reflectivity
layout(set = 0, binding = 4, rgba8) uniform writeonly image2D colorImage;
layout(std430, set = 0, binding = 5) writeonly buffer DepthBuffer { float depth[]; };
layout(std430, set = 0, binding = 6) writeonly buffer HeatBuffer { uint heat[]; };

#define OCTREE params.octree

#include "traversal.glsl"

vec3 skyColor(vec3 d)
{
    float h = clamp(d.y * 0.5 + 0.5, 0.0, 1.0);
    return mix(vec3(0.85, 0.88, 0.92), params.skyColor.rgb, h);
}

void main()
{
    ivec2 pixel = ivec2(gl_GlobalInvocationID.xy);
    ivec2 imageSize = params.image.xy;
    if (pixel.x >= imageSize.x || pixel.y >= imageSize.y) return;

    int flags = params.image.z;
    bool useOctree = (flags & RENDER_FLAG_OCTREE) != 0;
    bool shadows = (flags & RENDER_FLAG_SHADOWS) != 0;
    int bounces = params.image.w;

    // DESIGN.md camera convention: u, v through the pixel centre, y = 0 is the top row.
    float u = (float(pixel.x) + 0.5) / float(imageSize.x) * 2.0 - 1.0;
    float v = 1.0 - (float(pixel.y) + 0.5) / float(imageSize.y) * 2.0;
    vec3 o = params.cameraPosition.xyz;
    vec3 d = normalize(params.cameraForward.xyz + u * params.cameraRight.xyz + v * params.cameraUp.xyz);
    vec3 sun = params.sunDirection.xyz;
    float ambient = params.skyColor.w;

    vec3 radiance = vec3(0.0);
    vec3 throughput = vec3(1.0);
    uint steps = 0u;
    float primaryDepth = 1.0 / 0.0;
    bool startInside = false;
    ivec3 start = ivec3(0);

    for (int bounce = 0; bounce <= bounces; ++bounce) {
        TraceResult hit = traceVolume(o, d, 0.0, kHuge, startInside, start, useOctree);
        steps += hit.steps;
        if (!hit.hit) {
            radiance += throughput * skyColor(d);
            break;
        }
        if (bounce == 0) primaryDepth = hit.t;
        vec3 n = faceNormal(hit, d);
        vec3 p = o + d * hit.t;
        vec4 material = palette[hit.material];
        float diffuse = max(dot(n, sun), 0.0);
        float lit = diffuse > 0.0 ? 1.0 : 0.0;
        if (shadows && diffuse > 0.0) {
            TraceResult blocker = traceVolume(p, sun, 0.0, kHuge, true, hit.previous, useOctree);
            steps += blocker.steps;
            if (blocker.hit) lit = 0.0;
        }
        // A little sky light from above keeps faces in shadow readable.
        float skyLight = ambient * (0.75 + 0.25 * n.y);
        vec3 local = material.rgb * (skyLight + (1.0 - ambient) * diffuse * lit);
        float reflectivity = bounce < bounces ? material.a : 0.0;
        radiance += throughput * (1.0 - reflectivity) * local;
        throughput *= reflectivity;
        if (reflectivity <= 0.0) break;
        o = p;
        d = reflect(d, n);
        startInside = true;
        start = hit.previous;
    }

    uint index = uint(pixel.y * imageSize.x + pixel.x);
    imageStore(colorImage, pixel, vec4(pow(clamp(radiance, 0.0, 1.0), vec3(1.0 / 2.2)), 1.0));
    depth[index] = primaryDepth;
    heat[index] = steps;
}
