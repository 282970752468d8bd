// gr.cylinder: radius 1 about the y axis, y in [-1, 1], capped (the community unit
// cylinder), in its object frame. A solid: the side's interval and the caps' slab meet.
#pragma once
#include "math.h"
#include "shapes/crossing.h"
#include "shapes/shape.h"

namespace rt {

inline int cylinder_crossings(const Vec3& o, const Vec3& d, Crossing* out) {
    double ty0, ty1, sy0, sy1;
    if (!slab_interval(o.y, d.y, -1.0, 1.0, ty0, ty1, sy0, sy1)) return 0;
    // Side: x^2 + z^2 <= 1 along the line.
    double a = d.x * d.x + d.z * d.z, b = o.x * d.x + o.z * d.z, c = o.x * o.x + o.z * o.z - 1.0;
    double ts0 = -INFINITY, ts1 = INFINITY;
    if (a == 0) {
        if (c > 0) return 0;  // parallel to the axis, outside the side
    } else if (solve_quadratic_half(a, b, c, ts0, ts1) != 2) {
        return 0;
    }
    bool cap_in = ty0 > ts0, cap_out = ty1 < ts1;
    double t_in = cap_in ? ty0 : ts0, t_out = cap_out ? ty1 : ts1;
    if (!(t_in <= t_out)) return 0;
    auto normal = [&](double t, bool cap, double s) {
        if (cap) return Vec3(0, s, 0);
        Vec3 p = o + d * t;
        return Vec3(p.x, 0, p.z);
    };
    out[0] = {t_in, normal(t_in, cap_in, sy0), true};
    out[1] = {t_out, normal(t_out, cap_out, sy1), false};
    return 2;
}

// Side: u = 0.5 + atan2(x, z) / 2pi (as the sphere), v = (y + 1) / 2. Caps: planar,
// u = (x + 1) / 2 and v = (1 - z) / 2 on top (read from above with -z up, as the box's
// top face), v = (z + 1) / 2 on the bottom; dp/du x dp/dv points outward everywhere.
inline void planar_cap_uv(const Vec3& p, bool top, double& u, double& v, Vec3& dpdu, Vec3& dpdv) {
    u = (p.x + 1) / 2;
    v = top ? (1 - p.z) / 2 : (p.z + 1) / 2;
    dpdu = Vec3(2, 0, 0);
    dpdv = Vec3(0, 0, top ? -2 : 2);
}

inline void cylinder_uv(const Vec3& p, const Vec3& n, double& u, double& v, Vec3& dpdu, Vec3& dpdv) {
    if (std::fabs(n.y) > std::max(std::fabs(n.x), std::fabs(n.z))) {
        planar_cap_uv(p, n.y > 0, u, v, dpdu, dpdv);
        return;
    }
    u = 0.5 + std::atan2(p.x, p.z) / (2 * M_PI);
    v = (p.y + 1) / 2;
    dpdu = Vec3(p.z, 0, -p.x) * (2 * M_PI);
    dpdv = Vec3(0, 2, 0);
}

struct CylinderShape : ShapeDefaults<CylinderShape> {
    static constexpr const char* name = "cylinder";
    static bool intersect(const double*, const Vec3& o, const Vec3& d, double t0, double t1, double& t, Vec3& n) {
        return first_crossing([&](Crossing* c) { return cylinder_crossings(o, d, c); }, t0, t1, t, n);
    }
    static int crossings(const double*, const Vec3& o, const Vec3& d, Crossing* c, bool&) {
        return cylinder_crossings(o, d, c);
    }
    static void uv(const double*, const Vec3& p, const Vec3& n, double& u, double& v, Vec3& dpdu, Vec3& dpdv) {
        cylinder_uv(p, n, u, v, dpdu, dpdv);
    }
    static Bounds3 world_bounds(const double*, const Affine& a) {
        return around(translation_of(a), [&](int i) { return std::fabs(a.m[i][1]) + circle_half(a, i); });
    }
};

}  // namespace rt
