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
