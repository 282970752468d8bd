// gr.cone: apex at (0, 1, 0), base of radius 1 at y = -1, capped: the radius at height y
// is (1 - y) / 2, and it spans y in [-1, 1] like the cylinder. A convex solid: the side's
// inside along the line meets the slab -1 <= y <= 1 in one interval.
#pragma once
#include "math.h"
#include "shapes/crossing.h"
#include "shapes/cylinder.h"

namespace rt {

// g(p) = x^2 + z^2 - ((1 - y) / 2)^2 <= 0 is the double cone; in the slab only the lower
// nappe (y <= 1) remains. Its gradient (2x, (1 - y) / 2, 2z) is the outward side normal.
inline Vec3 cone_side_normal(const Vec3& p) {
    if (p.y >= 1.0 - 1e-12) return Vec3(0, 1, 0);  // the apex: any upward normal
    return Vec3(2 * p.x, (1 - p.y) / 2, 2 * p.z);
}

inline int cone_crossings(const Vec3& o, const Vec3& d, Crossing* out) {
    double ty0, ty1, sy0, sy1;
    if (!slab_interval(o.y, d.y, -1.0, 1.0, ty0, ty1, sy0, sy1)) return 0;
    double h = 1.0 - o.y;
    double a = d.x * d.x + d.z * d.z - d.y * d.y / 4;
    double b = o.x * d.x + o.z * d.z + h * d.y / 4;
    double c = o.x * o.x + o.z * o.z - h * h / 4;
    // Where g <= 0 along the line: one interval (a > 0), two half-lines (a < 0: the line
    // is steeper than the side and crosses both nappes), or one half-line (a == 0).
    double lo[2], hi[2];
    int parts = 0;
    if (a == 0) {
        if (b == 0) {
            if (c > 0) return 0;
            lo[0] = -INFINITY;
            hi[0] = INFINITY;
            parts = 1;
        } else {
            double r = -c / (2 * b);
            if (b > 0) {
                lo[0] = -INFINITY;
                hi[0] = r;
            } else {
                lo[0] = r;
                hi[0] = INFINITY;
            }
            parts = 1;
        }
    } else {
        double t0, t1;
        if (solve_quadratic_half(a, b, c, t0, t1) != 2) {
            if (a > 0) return 0;
            lo[0] = -INFINITY;
            hi[0] = INFINITY;
            parts = 1;
        } else if (a > 0) {
            lo[0] = t0;
            hi[0] = t1;
            parts = 1;
        } else {
            lo[0] = -INFINITY;
            hi[0] = t0;
            lo[1] = t1;
            hi[1] = INFINITY;
            parts = 2;
        }
    }
    // The part inside the slab (the other nappe lies above y = 1, outside it).
    bool found = false;
    double t_in = 0, t_out = 0;
    bool cap_in = false, cap_out = false;
    for (int i = 0; i < parts; ++i) {
        bool ci = ty0 > lo[i], co = ty1 < hi[i];
        double a0 = ci ? ty0 : lo[i], a1 = co ? ty1 : hi[i];
        if (!(a0 <= a1)) continue;
        if (!found || a1 - a0 > t_out - t_in) {
            t_in = a0;
            t_out = a1;
            cap_in = ci;
            cap_out = co;
            found = true;
        }
    }
    if (!found || !std::isfinite(t_in) || !std::isfinite(t_out)) return 0;
    auto normal = [&](double t, bool cap, double s) { return cap ? Vec3(0, s, 0) : cone_side_normal(o + d * t); };
    out[0] = {t_in, normal(t_in, cap_in, sy0), true};
    out[1] = {t_out, normal(t_out, cap_out, sy1), false};
    return 2;
}

// Side: u = 0.5 + atan2(x, z) / 2pi, v = (y + 1) / 2 (0 at the base rim, 1 at the apex);
// the base: planar, as the cylinder's bottom cap.
inline void cone_uv(const Vec3& p, const Vec3& n, double& u, double& v, Vec3& dpdu, Vec3& dpdv) {
    if (n.y < 0 && std::fabs(n.y) > std::max(std::fabs(n.x), std::fabs(n.z))) {
        planar_cap_uv(p, false, u, v, dpdu, dpdv);
        return;
    }
    double phi = std::atan2(p.x, p.z);
    u = 0.5 + phi / (2 * M_PI);
    v = (p.y + 1) / 2;
    // p(u, v) = ((1 - v) sin phi, 2v - 1, (1 - v) cos phi), phi = 2pi (u - 0.5).
    dpdu = Vec3(p.z, 0, -p.x) * (2 * M_PI);
    dpdv = Vec3(-std::sin(phi), 2, -std::cos(phi));
}

struct ConeShape : ShapeDefaults<ConeShape> {
    static constexpr const char* name = "cone";
    static bool intersect(const double*, const Vec3& o, const Vec3& d, double t0, double t1, double& t, Vec3& n) {
        return first_crossing([&](Crossing* c) { return cone_crossings(o, d, c); }, t0, t1, t, n);
    }
    static int crossings(const double*, const Vec3& o, const Vec3& d, Crossing* c, bool&) {
        return cone_crossings(o, d, c);
    }
    static void uv(const double*, const Vec3& p, const Vec3& n, double& u, double& v, Vec3& dpdu, Vec3& dpdv) {
        cone_uv(p, n, u, v, dpdu, dpdv);
    }
    static Bounds3 world_bounds(const double*, const Affine& a) {
        Bounds3 b = around(a.point(Vec3(0, -1, 0)), [&](int i) { return circle_half(a, i); });  // the base
        b.extend(a.point(Vec3(0, 1, 0)));                                                       // the apex
        return b;
    }
};

}  // namespace rt
