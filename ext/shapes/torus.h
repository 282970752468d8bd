// gr.torus(name, r): major radius 1 in the xz-plane about the y axis, tube radius r, in
// its object frame. Solid where (|p|^2 + 1 - r^2)^2 - 4 (x^2 + z^2) < 0.
//
// The quartic is made well conditioned before it is solved: the direction is normalised
// and the origin moved to the point of the line closest to the centre, so every root lies
// in [-(1 + r), 1 + r] and the coefficients are of order 1 whatever the camera distance.
// poly_roots then isolates the roots between the derivative's roots (no Ferrari
// cancellation), so grazing rays and rays through the hole find every crossing.
#pragma once
#include "math.h"
#include "shapes/crossing.h"
#include "shapes/polynomial.h"
#include "shapes/shape.h"

namespace rt {

inline Vec3 torus_normal(const Vec3& p) {
    double rho = std::sqrt(p.x * p.x + p.z * p.z);
    if (rho < 1e-12) return Vec3(0, p.y >= 0 ? 1 : -1, 0);  // only a self-crossing torus (r >= 1)
    // From the nearest point of the core circle to p: exact, unlike the gradient near it.
    return Vec3(p.x - p.x / rho, p.y, p.z - p.z / rho);
}

inline int torus_crossings(double r, const Vec3& o_in, const Vec3& d_in, Crossing* out) {
    double len = length(d_in);
    Vec3 d = d_in / len;
    double tc = -dot(o_in, d);
    Vec3 o = o_in + d * tc;
    double R = 1 + r, m = dot(o, o);
    if (m > R * R) return 0;  // misses the bounding sphere
    double half = std::sqrt(R * R - m) * (1 + 1e-9) + 1e-12;
    double lo = -half, hi = half;
    // Only the slab |y| <= r can hold roots: a far tighter interval for the solver.
    if (d.y != 0) {
        double a = (-r - o.y) / d.y, b = (r - o.y) / d.y;
        if (a > b) std::swap(a, b);
        double pad = 1e-9 * half + 1e-12;
        lo = std::max(lo, a - pad);
        hi = std::min(hi, b + pad);
        if (lo > hi) return 0;
    } else if (std::fabs(o.y) > r) {
        return 0;
    }
    // (s^2 + 2 n s + k)^2 - 4 ((ox + s dx)^2 + (oz + s dz)^2), n = o.d = 0 after the shift.
    double n = dot(o, d), k = m + 1 - r * r;
    double c[5];
    c[4] = 1;
    c[3] = 4 * n;
    c[2] = 4 * n * n + 2 * k - 4 * (d.x * d.x + d.z * d.z);
    c[1] = 4 * n * k - 8 * (o.x * d.x + o.z * d.z);
    c[0] = k * k - 4 * (o.x * o.x + o.z * o.z);
    double s[4];
    int count = poly_roots(c, 4, lo, hi, s);
    // Entering where the quartic falls through zero (outside is positive).
    double dc[4] = {c[1], 2 * c[2], 3 * c[3], 4 * c[4]};
    int kept = 0;
    for (int i = 0; i < count; ++i) {
        Vec3 p = o + d * s[i];
        out[kept++] = {(tc + s[i]) / len, torus_normal(p), poly_eval(dc, 3, s[i]) < 0};
    }
    return kept;
}

// u = 0.5 + atan2(x, z) / 2pi around the y axis (as the sphere); v = 0.5 + theta / 2pi
// around the tube, theta = atan2(y, rho - 1): v = 0.5 on the outer equator, 0.75 on top,
// 0 / 1 on the inner equator. p = ((1 + r cos theta) sin phi, r sin theta, (1 + r cos theta) cos phi).
inline void torus_uv(double r, const Vec3& p, double& u, double& v, Vec3& dpdu, Vec3& dpdv) {
    double phi = std::atan2(p.x, p.z);
    double rho = std::sqrt(p.x * p.x + p.z * p.z);
    double theta = std::atan2(p.y, rho - 1);
    u = 0.5 + phi / (2 * M_PI);
    v = 0.5 + theta / (2 * M_PI);
    double w = 1 + r * std::cos(theta);
    dpdu = Vec3(w * std::cos(phi), 0, -w * std::sin(phi)) * (2 * M_PI);
    dpdv = Vec3(-r * std::sin(theta) * std::sin(phi), r * std::cos(theta), -r * std::sin(theta) * std::cos(phi)) *
           (2 * M_PI);
}

struct TorusShape : ShapeDefaults<TorusShape> {
    static constexpr const char* name = "torus";
    static constexpr std::array<const char*, 1> params{"tube_radius"};
    static bool intersect(const double* q, const Vec3& o, const Vec3& d, double t0, double t1, double& t, Vec3& n) {
        return first_crossing([&](Crossing* c) { return torus_crossings(q[0], o, d, c); }, t0, t1, t, n);
    }
    static int crossings(const double* q, const Vec3& o, const Vec3& d, Crossing* c, bool&) {
        return torus_crossings(q[0], o, d, c);
    }
    static void uv(const double* q, const Vec3& p, const Vec3&, double& u, double& v, Vec3& dpdu, Vec3& dpdv) {
        torus_uv(q[0], p, u, v, dpdu, dpdv);
    }
    static void bounds(const double* q, Vec3& lo, Vec3& hi) {
        double r = q[0];
        lo = Vec3(-1 - r, -r, -1 - r);
        hi = Vec3(1 + r, r, 1 + r);
    }
    static Bounds3 world_bounds(const double* q, const Affine& a) {
        double r = q[0];
        return around(translation_of(a), [&](int i) { return circle_half(a, i) + r * sphere_half(a, i); });
    }
};

}  // namespace rt
