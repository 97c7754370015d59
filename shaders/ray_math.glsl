// Ray arithmetic shared by the traversal and the beam pass.

const float kHuge = 1e30;

vec3 safeInverse(vec3 d)
{
    // A zero component becomes a huge finite slope: (face - o) * 1e30 then never wins the min and
    // never produces NaN from 0 * inf.
    return vec3(d.x != 0.0 ? 1.0 / d.x : kHuge, d.y != 0.0 ? 1.0 / d.y : kHuge, d.z != 0.0 ? 1.0 / d.z : kHuge);
}
