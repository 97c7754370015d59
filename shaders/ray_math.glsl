// Ray arithmetic shared by the traversal and the beam pass.

const float kHuge = 1e30;

vec3 safeInverse(vec3 d)
{
    // A zero component becomes a huge finite slope: (face - o) * 1e30 then never wins the min and
    // never produces NaN from 0 * inf.
    return vec3(d.x != 0.0 ? 1.0 / d.x : kHuge, d.y != 0.0 ? 1.0 / d.y : kHuge, d.z != 0.0 ? 1.0 / d.z : kHuge);
}

// A ray in an entity's local space, from the rows of its EntityRecord.worldToLocal (R^T in xyz, the
// translation in w). The rotation is orthonormal, so t along localD is t along d.
void rayToEntity(vec4 row0, vec4 row1, vec4 row2, vec3 o, vec3 d, out vec3 localO, out vec3 localD)
{
    localO = vec3(dot(row0.xyz, o), dot(row1.xyz, o), dot(row2.xyz, o)) + vec3(row0.w, row1.w, row2.w);
    localD = vec3(dot(row0.xyz, d), dot(row1.xyz, d), dot(row2.xyz, d));
}

// Where the ray from o with direction d (invD = safeInverse(d)) enters the box [lo, hi] (0 from
// inside it), kHuge if it misses it.
float boxEntry(vec3 o, vec3 invD, vec3 lo, vec3 hi)
{
    vec3 t0 = (lo - o) * invD, t1 = (hi - o) * invD;
    vec3 tn = min(t0, t1), tf = max(t0, t1);
    float entry = max(max(tn.x, tn.y), max(tn.z, 0.0));
    return entry <= min(min(tf.x, tf.y), tf.z) ? entry : kHuge;
}

// Where a cone of rays from o around unit axis d (invD = safeInverse(d)), half-angle theta, can first
// meet the box [lo, hi], kHuge if it cannot. A point p of the box inside the cone lies within
// |p - o| tan(theta) of the axis, so the axis passes through the box grown by that much, and it
// enters that grown box no later than at p's projection on it, no further than |p - o|. (The beam
// pass's entity boxes, the surface splat's cells.)
float coneEntry(vec3 o, vec3 invD, float tanTheta, vec3 lo, vec3 hi)
{
    vec3 farCorner = max(abs(lo - o), abs(hi - o));
    float grow = length(farCorner) * tanTheta + 0.01;
    return boxEntry(o, invD, lo - grow, hi + grow);
}

