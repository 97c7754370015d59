// Optional 3x3 median filter (thesis 4.5) per colour channel. The raycaster is exact and needs no
// hiding; this stays as a setting for comparison with the thesis images.
#version 450
layout(local_size_x = 8, local_size_y = 8) in;
layout(set = 0, binding = 0, rgba8) uniform readonly image2D source;
layout(set = 0, binding = 1, rgba8) uniform writeonly image2D target;

void sort2(inout vec3 a, inout vec3 b) { vec3 lo = min(a, b); b = max(a, b); a = lo; }

void main()
{
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    ivec2 size = imageSize(source);
    if (p.x >= size.x || p.y >= size.y) return;
    vec3 v[9];
    int k = 0;
    for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx)
            v[k++] = imageLoad(source, clamp(p + ivec2(dx, dy), ivec2(0), size - 1)).rgb;
    // Median of 9 by a partial sorting network (Paeth / Smith).
    sort2(v[1], v[2]); sort2(v[4], v[5]); sort2(v[7], v[8]);
    sort2(v[0], v[1]); sort2(v[3], v[4]); sort2(v[6], v[7]);
    sort2(v[1], v[2]); sort2(v[4], v[5]); sort2(v[7], v[8]);
    sort2(v[0], v[3]); sort2(v[5], v[8]); sort2(v[4], v[7]);
    sort2(v[3], v[6]); sort2(v[1], v[4]); sort2(v[2], v[5]);
    sort2(v[4], v[7]); sort2(v[4], v[2]); sort2(v[6], v[4]);
    sort2(v[4], v[2]);
    imageStore(target, p, vec4(v[4], 1.0));
}
