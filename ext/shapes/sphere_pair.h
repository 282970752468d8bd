// The unit sphere's test (sphere.h, intersect_unit_sphere) for two rays at once, in SSE2
// registers: the same operations in the same order on each lane, each correctly rounded,
// so each lane's roots are the same bits as the one-ray test's. Spheres are the commonest
// primitive, and their test (a transform, a square root, two divisions) was a quarter of
// a Whitted render; paired, the latencies of two rays overlap.
#pragma once
#include <emmintrin.h>

#include "math.h"

namespace rt {

// Two world rays (lane 0 and lane 1) against the unit sphere behind `inv` (object from
// world). hit[k]: whether lane k meets it within its (tmin, tmax); t[k] its nearest such
// root; o_obj, d_obj: the object-space rays (for the normal, o_obj + d_obj t).
struct SpherePair {
    bool hit[2];
    double t[2];
    Vec3 o_obj[2], d_obj[2];
};

inline SpherePair intersect_unit_sphere_pair(const Affine& inv, const Vec3 o[2], const Vec3 d[2], const double tmin[2],
                                             const double tmax[2]) {
    auto pair = [](double a, double b) { return _mm_set_pd(b, a); };
    const __m128d ox = pair(o[0].x, o[1].x), oy = pair(o[0].y, o[1].y), oz = pair(o[0].z, o[1].z);
    const __m128d dx = pair(d[0].x, d[1].x), dy = pair(d[0].y, d[1].y), dz = pair(d[0].z, d[1].z);
    const auto& m = inv.m;
    auto row_point = [&](int r) {  // Affine::point's row r: ((m0 x + m1 y) + m2 z) + m3
        return _mm_add_pd(
            _mm_add_pd(_mm_add_pd(_mm_mul_pd(_mm_set1_pd(m[r][0]), ox), _mm_mul_pd(_mm_set1_pd(m[r][1]), oy)),
                       _mm_mul_pd(_mm_set1_pd(m[r][2]), oz)),
            _mm_set1_pd(m[r][3]));
    };
    auto row_vector = [&](int r) {  // Affine::vector's row r: (m0 x + m1 y) + m2 z
        return _mm_add_pd(_mm_add_pd(_mm_mul_pd(_mm_set1_pd(m[r][0]), dx), _mm_mul_pd(_mm_set1_pd(m[r][1]), dy)),
                          _mm_mul_pd(_mm_set1_pd(m[r][2]), dz));
    };
    const __m128d px = row_point(0), py = row_point(1), pz = row_point(2);
    const __m128d vx = row_vector(0), vy = row_vector(1), vz = row_vector(2);
    auto dot = [](__m128d ax, __m128d ay, __m128d az, __m128d bx, __m128d by, __m128d bz) {
        return _mm_add_pd(_mm_add_pd(_mm_mul_pd(ax, bx), _mm_mul_pd(ay, by)), _mm_mul_pd(az, bz));
    };
    const __m128d a = dot(vx, vy, vz, vx, vy, vz), b = dot(px, py, pz, vx, vy, vz);
    const __m128d c = _mm_sub_pd(dot(px, py, pz, px, py, pz), _mm_set1_pd(1.0));
    const __m128d disc = _mm_sub_pd(_mm_mul_pd(b, b), _mm_mul_pd(a, c));
    SpherePair out;
    alignas(16) double dv[2], t0v[2], t1v[2];
    _mm_store_pd(dv, disc);
    // q = -(b + copysign(sqrt(disc), b)); t0 = q / a; t1 = q != 0 ? c / q : t0; ordered.
    const __m128d sign = _mm_set1_pd(-0.0);
    const __m128d s = _mm_sqrt_pd(disc);
    const __m128d q = _mm_xor_pd(_mm_add_pd(b, _mm_or_pd(_mm_andnot_pd(sign, s), _mm_and_pd(sign, b))), sign);
    const __m128d t0 = _mm_div_pd(q, a);
    const __m128d nonzero = _mm_cmpneq_pd(q, _mm_setzero_pd());
    const __m128d t1 = _mm_or_pd(_mm_and_pd(nonzero, _mm_div_pd(c, q)), _mm_andnot_pd(nonzero, t0));
    const __m128d swap = _mm_cmpgt_pd(t0, t1);
    _mm_store_pd(t0v, _mm_or_pd(_mm_and_pd(swap, t1), _mm_andnot_pd(swap, t0)));
    _mm_store_pd(t1v, _mm_or_pd(_mm_and_pd(swap, t0), _mm_andnot_pd(swap, t1)));
    alignas(16) double x[2], y[2], z[2];
    _mm_store_pd(x, px), _mm_store_pd(y, py), _mm_store_pd(z, pz);
    for (int k = 0; k < 2; ++k) out.o_obj[k] = {x[k], y[k], z[k]};
    _mm_store_pd(x, vx), _mm_store_pd(y, vy), _mm_store_pd(z, vz);
    for (int k = 0; k < 2; ++k) out.d_obj[k] = {x[k], y[k], z[k]};
    for (int k = 0; k < 2; ++k) {
        out.hit[k] = false;
        if (dv[k] < 0) continue;
        double t = t0v[k];
        if (!(t > tmin[k] && t < tmax[k])) {
            t = t1v[k];
            if (!(t > tmin[k] && t < tmax[k])) continue;
        }
        out.hit[k] = true;
        out.t[k] = t;
    }
    return out;
}

}  // namespace rt
