// Coverage of one GpuEdit at voxel p and the material it leaves, with the exact rules of
// voxel/edit_command.cpp. Spheres and capsules are first tested in float with an error bound: only
// voxels whose float distance lies within that bound of the radius (a shell a few ulps thick) go to
// the exact double arithmetic of edit_exact.glsl, so the answer is always the CPU reference's.
#include "edit_exact.glsl"

float dot3(vec3 a, vec3 b) { return (a.x * b.x + a.y * b.y) + a.z * b.z; }
float maxAbs(vec3 a) { return max(max(abs(a.x), abs(a.y)), abs(a.z)); }

// Float pre-test: 1 covered, 0 not covered, -1 undecided (too close to call, or not finite).
// Float adds and multiplies are correctly rounded in Vulkan (contraction to fma only makes them more
// accurate); a denormal flushed to zero moves a value by less than 2^-126, far inside the margins.
int floatSphereCovers(uvec4 sphere, ivec3 p)
{
    vec3 d = (vec3(p) + 0.5) - uintBitsToFloat(sphere.xyz);
    float r = uintBitsToFloat(sphere.w);
    float dd = dot3(d, d), r2 = r * r;
    // float: d, its squares and their sum carry at most ~5 ulps of relative error; the double
    // reference far less. 16 ulps of margin, plus an absolute floor for underflow.
    float margin = 9.5367431640625e-7 * max(dd, r2) + 1e-30;
    float gap = dd - r2;
    if (abs(gap) > margin) return gap < 0.0 ? 1 : 0; // false for NaN or infinite margins
    return -1;
}

int floatCapsuleCovers(uvec4 from, uvec4 to, float r, ivec3 p)
{
    vec3 a = uintBitsToFloat(from.xyz), b = uintBitsToFloat(to.xyz);
    vec3 pc = vec3(p) + 0.5;
    vec3 ab = b - a;
    float len2 = dot3(ab, ab);
    float t = len2 > 0.0 ? clamp(dot3(pc - a, ab) / len2, 0.0, 1.0) : 0.0;
    vec3 d = pc - (a + t * ab);
    float dd = dot3(d, d), r2 = r * r;
    // The closest point carries an absolute error of ~50 ulps of the largest coordinate M (t's
    // error times |ab| is bounded by the error of dot(pc - a, ab) over |ab|), so dd is off by at
    // most ~2 * 50 ulp * M * |d| + (50 ulp * M)^2 + a few ulps of dd.
    float M = max(maxAbs(pc), max(maxAbs(a), maxAbs(b)));
    float s2 = max(dd, r2);
    float margin = 1.52587890625e-5 * M * sqrt(s2) + 5.820766091346741e-11 * M * M + 9.5367431640625e-7 * s2 + 1e-30;
    float gap = dd - r2;
    if (abs(gap) > margin) return gap < 0.0 ? 1 : 0;
    return -1;
}

bool sphereCovers(GpuEdit e, ivec3 p, bool forceExact)
{
    int quick = forceExact ? -1 : floatSphereCovers(e.sphere, p);
    return quick >= 0 ? quick == 1 : exactSphereCovers(e.sphere, p);
}

bool capsuleCovers(GpuEdit e, ivec3 p, bool forceExact)
{
    int quick = forceExact ? -1 : floatCapsuleCovers(e.from, e.to, uintBitsToFloat(e.sphere.w), p);
    return quick >= 0 ? quick == 1 : exactCapsuleCovers(e.from, e.to, e.sphere.w, p);
}

bool boxCovers(GpuEdit e, ivec3 p) { return all(greaterThanEqual(p, e.boxMin.xyz)) && all(lessThan(p, e.boxMax.xyz)); }

// editResult() of voxel/edit_command.cpp. Regions are handled by the caller (they need the data).
uint editResult(GpuEdit e, uint before, ivec3 p, bool forceExact)
{
    int op = e.op.x;
    uint material = uint(e.op.y);
    if (op == EDIT_OP_SET || op == EDIT_OP_FILL_BOX || op == EDIT_OP_CARVE_BOX) {
        if (!boxCovers(e, p)) return before;
        return op == EDIT_OP_CARVE_BOX ? 0u : material;
    }
    if (op == EDIT_OP_FILL_SPHERE || op == EDIT_OP_CARVE_SPHERE || op == EDIT_OP_PAINT) {
        if (op == EDIT_OP_PAINT && before == 0u) return before; // paint never fills: skip the test
        if (!sphereCovers(e, p, forceExact)) return before;
        return op == EDIT_OP_CARVE_SPHERE ? 0u : material;
    }
    if (op == EDIT_OP_FILL_CAPSULE || op == EDIT_OP_CARVE_CAPSULE) {
        if (!capsuleCovers(e, p, forceExact)) return before;
        return op == EDIT_OP_CARVE_CAPSULE ? 0u : material;
    }
    return before;
}
