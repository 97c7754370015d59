// IEEE double arithmetic (round to nearest, ties to even) in 64-bit integers, for the edit coverage
// tests: the CPU reference decides spheres and capsules in double precision (voxel/edit_command.cpp),
// and the device is not asked for shaderFloat64, so the boundary cases are settled here bit for bit.
//
// Domain: finite values whose exponents stay far inside double's normal range. That holds for every
// edit that reaches the GPU: editBounds() rejects non-finite inputs, float inputs are at most 2^128,
// voxel centres are at least 0.5, so squares stay below 2^260 and the smallest non-zero
// intermediate (t * ab of a capsule) stays above 2^-700. Denormals, infinities and NaN never occur.
//
// Every value is sign, 53-bit mantissa with the top bit set (or zero) and a binary exponent. Adds,
// multiplies and divides produce a wider integer whose dropped bits are "jammed" into its lowest bit
// (sticky), with at least two bits between that sticky bit and the rounding position, so rounding the
// wide integer rounds the exact result.
#extension GL_ARB_gpu_shader_int64 : require

struct Dbl {
    uint64_t m; // 0, or 2^52 <= m < 2^53
    int e;      // value = m * 2^e
    bool neg;
};

Dbl dblZero() { return Dbl(0ul, 0, false); }

int msb64(uint64_t v)
{
    uvec2 halves = unpackUint2x32(v);
    return halves.y != 0u ? 32 + findMSB(halves.y) : findMSB(halves.x);
}

// m * 2^e rounded to 53 bits; m may carry a sticky bit in its lowest position.
Dbl dblRound(uint64_t m, int e, bool neg)
{
    if (m == 0ul) return dblZero();
    int top = msb64(m);
    if (top <= 52) return Dbl(m << uint(52 - top), e - (52 - top), neg);
    int k = top - 52;
    uint64_t q = m >> uint(k);
    uint64_t rest = m & ((1ul << uint(k)) - 1ul);
    uint64_t halfway = 1ul << uint(k - 1);
    if (rest > halfway || (rest == halfway && (q & 1ul) != 0ul)) q += 1ul;
    e += k;
    if (q == (1ul << 53)) {
        q >>= 1u;
        e += 1;
    }
    return Dbl(q, e, neg);
}

// Exact widening of a float given by its bit pattern (denormal floats included).
Dbl dblFromFloatBits(uint bits)
{
    bool neg = (bits >> 31) != 0u;
    int exponent = int((bits >> 23) & 0xffu);
    uint mantissa = bits & 0x7fffffu;
    if (exponent == 0) return dblRound(uint64_t(mantissa), -149, neg);
    return dblRound(uint64_t(mantissa | 0x800000u), exponent - 150, neg);
}

// double(i) + 0.5 for a voxel index i >= 0: exact.
Dbl dblVoxelCentre(int i) { return dblRound(uint64_t(2 * i + 1), -1, false); }

Dbl dblNegate(Dbl a)
{
    a.neg = !a.neg;
    return a;
}

Dbl dblAdd(Dbl a, Dbl b)
{
    if (a.m == 0ul) return b;
    if (b.m == 0ul) return a;
    if (a.e < b.e || (a.e == b.e && a.m < b.m)) { // |a| >= |b| from here on
        Dbl t = a;
        a = b;
        b = t;
    }
    int shift = a.e - b.e;
    uint64_t A = a.m << 10u; // 10 guard bits: below 2^63, so A + B cannot overflow
    uint64_t B = b.m << 10u;
    if (shift >= 64) {
        B = 1ul;
    } else if (shift > 0) {
        uint64_t lost = B & ((1ul << uint(shift)) - 1ul);
        B = (B >> uint(shift)) | (lost != 0ul ? 1ul : 0ul);
    }
    uint64_t S = a.neg == b.neg ? A + B : A - B;
    return dblRound(S, a.e - 10, a.neg);
}

Dbl dblSub(Dbl a, Dbl b) { return dblAdd(a, dblNegate(b)); }

Dbl dblMul(Dbl a, Dbl b)
{
    if (a.m == 0ul || b.m == 0ul) return dblZero();
    uvec2 ah = unpackUint2x32(a.m), bh = unpackUint2x32(b.m);
    uint64_t a0 = uint64_t(ah.x), a1 = uint64_t(ah.y), b0 = uint64_t(bh.x), b1 = uint64_t(bh.y);
    uint64_t low = a0 * b0;
    uint64_t mid = a0 * b1 + a1 * b0; // < 2^54
    uint64_t lo = low + (mid << 32u);
    uint64_t carry = lo < low ? 1ul : 0ul;
    uint64_t hi = a1 * b1 + (mid >> 32u) + carry; // product = hi * 2^64 + lo, in [2^104, 2^106)
    uint64_t dropped = lo & ((1ul << 42u) - 1ul);
    uint64_t S = (hi << 22u) | (lo >> 42u) | (dropped != 0ul ? 1ul : 0ul);
    return dblRound(S, a.e + b.e + 42, a.neg != b.neg);
}

// a / b for b != 0: restoring division to 55 quotient bits plus a sticky bit.
Dbl dblDiv(Dbl a, Dbl b)
{
    if (a.m == 0ul) return dblZero();
    uint64_t rest = a.m;
    int e = a.e - b.e;
    if (rest < b.m) {
        rest <<= 1u;
        e -= 1;
    }
    uint64_t q = 0ul;
    for (int i = 0; i < 55; ++i) {
        q <<= 1u;
        if (rest >= b.m) {
            rest -= b.m;
            q |= 1ul;
        }
        rest <<= 1u;
    }
    if (rest != 0ul) q |= 1ul;
    return dblRound(q, e - 54, a.neg != b.neg);
}

bool dblIsNegative(Dbl a) { return a.neg && a.m != 0ul; }

// |a| <= |b|
bool dblMagnitudeLessEqual(Dbl a, Dbl b)
{
    if (a.m == 0ul) return true;
    if (b.m == 0ul) return false;
    return a.e < b.e || (a.e == b.e && a.m <= b.m);
}

bool dblLessEqual(Dbl a, Dbl b)
{
    bool an = dblIsNegative(a), bn = dblIsNegative(b);
    if (an != bn) return an;
    return an ? dblMagnitudeLessEqual(b, a) : dblMagnitudeLessEqual(a, b);
}

bool dblLess(Dbl a, Dbl b) { return !dblLessEqual(b, a); }

Dbl dblOne() { return Dbl(1ul << 52, -52, false); }

// (a.x * b.x + a.y * b.y) + a.z * b.z, the order of the CPU reference.
Dbl dblDot(Dbl ax, Dbl ay, Dbl az, Dbl bx, Dbl by, Dbl bz)
{
    return dblAdd(dblAdd(dblMul(ax, bx), dblMul(ay, by)), dblMul(az, bz));
}

// The IEEE bit pattern (for tests comparing against the CPU's doubles).
uvec2 dblBits(Dbl a)
{
    if (a.m == 0ul) return uvec2(0u, a.neg ? 0x80000000u : 0u);
    uint64_t bits = (a.m - (1ul << 52)) | (uint64_t(a.e + 52 + 1023) << 52u);
    if (a.neg) bits |= 1ul << 63u;
    return unpackUint2x32(bits);
}

Dbl dblFromBits(uvec2 halves)
{
    uint64_t bits = packUint2x32(halves);
    bool neg = (bits >> 63u) != 0ul;
    int exponent = int((bits >> 52u) & 0x7fful);
    uint64_t mantissa = bits & ((1ul << 52u) - 1ul);
    if (exponent == 0) return dblRound(mantissa, -1074, neg); // zero (denormals are outside the domain)
    return Dbl(mantissa | (1ul << 52u), exponent - 1075, neg);
}

// ---- the coverage formulas of voxel/edit_command.cpp, in exact double

bool exactSphereCovers(uvec4 sphere, ivec3 p)
{
    Dbl dx = dblSub(dblVoxelCentre(p.x), dblFromFloatBits(sphere.x));
    Dbl dy = dblSub(dblVoxelCentre(p.y), dblFromFloatBits(sphere.y));
    Dbl dz = dblSub(dblVoxelCentre(p.z), dblFromFloatBits(sphere.z));
    Dbl r = dblFromFloatBits(sphere.w);
    return dblLessEqual(dblDot(dx, dy, dz, dx, dy, dz), dblMul(r, r));
}

bool exactCapsuleCovers(uvec4 from, uvec4 to, uint radiusBits, ivec3 p)
{
    Dbl ax = dblFromFloatBits(from.x), ay = dblFromFloatBits(from.y), az = dblFromFloatBits(from.z);
    Dbl abx = dblSub(dblFromFloatBits(to.x), ax);
    Dbl aby = dblSub(dblFromFloatBits(to.y), ay);
    Dbl abz = dblSub(dblFromFloatBits(to.z), az);
    Dbl px = dblVoxelCentre(p.x), py = dblVoxelCentre(p.y), pz = dblVoxelCentre(p.z);
    Dbl len2 = dblDot(abx, aby, abz, abx, aby, abz);
    Dbl t = dblZero();
    if (len2.m != 0ul) {
        t = dblDiv(dblDot(dblSub(px, ax), dblSub(py, ay), dblSub(pz, az), abx, aby, abz), len2);
        if (dblLess(t, dblZero())) t = dblZero();
        else if (dblLess(dblOne(), t)) t = dblOne();
    }
    Dbl dx = dblSub(px, dblAdd(ax, dblMul(t, abx)));
    Dbl dy = dblSub(py, dblAdd(ay, dblMul(t, aby)));
    Dbl dz = dblSub(pz, dblAdd(az, dblMul(t, abz)));
    Dbl r = dblFromFloatBits(radiusBits);
    return dblLessEqual(dblDot(dx, dy, dz, dx, dy, dz), dblMul(r, r));
}
