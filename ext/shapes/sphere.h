// The unit sphere (centre 0, radius 1) in its object frame. gr.sphere and gr.nh_sphere
// both become this shape; an nh_sphere's centre and radius go into its matrix.
#pragma once
#include "math.h"
#include "shapes/crossing.h"
#include "shapes/shape.h"

namespace rt {

// Nearest t in (tmin, tmax) where o + t d meets the unit sphere; d need not be unit
// length (object-space rays keep the world t). Returns false on a miss.
inline bool intersect_unit_sphere(const Vec3& o, const Vec3& d, double tmin, double tmax, double& t_hit, Vec3& n_obj) {
    double a = dot(d, d), b = dot(o, d), c = dot(o, o) - 1.0;
    double disc = b * b - a * c;
    if (disc < 0) return false;
    // The stable pair of roots: q has no cancellation, t0 = q/a and t1 = c/q.
    double q = -(b + std::copysign(std::sqrt(disc), b));
    double t0 = q / a, t1 = (q != 0) ? c / q : t0;
    if (t0 > t1) std::swap(t0, t1);
    double t = t0;
    if (!(t > tmin && t < tmax)) {
        t = t1;
        if (!(t > tmin && t < tmax)) return false;
    }
    t_hit = t;
    n_obj = o + d * t;
    return true;
}

// Both crossings of the line o + t d with the unit sphere (CSG); returns the count.
inline int unit_sphere_crossings(const Vec3& o, const Vec3& d, Crossing* out) {
    double t0, t1;
    if (solve_quadratic_half(dot(d, d), dot(o, d), dot(o, o) - 1.0, t0, t1) != 2) return 0;
    out[0] = {t0, o + d * t0, true};
    out[1] = {t1, o + d * t1, false};
    return 2;
}

// Latitude/longitude coordinates: u = 0.5 + atan2(x, z) / 2pi (u = 0.5 faces +z, towards a
// classic camera), v = acos(-y) / pi (0 at the south pole y = -1, 1 at the north pole).
inline void sphere_uv(const Vec3& p, double& u, double& v, Vec3& dpdu, Vec3& dpdv) {
    double y = std::clamp(p.y, -1.0, 1.0);
    double phi = std::atan2(p.x, p.z);
    u = 0.5 + phi / (2 * M_PI);
    v = std::acos(-y) / M_PI;
    dpdu = Vec3(p.z, 0, -p.x) * (2 * M_PI);
    double r = std::sqrt(std::max(0.0, 1.0 - y * y));
    // At the poles longitude is undefined; any tangent in the pole's plane serves.
    if (r < 1e-12) {
        dpdv = Vec3(0, 0, M_PI);
        return;
    }
    dpdv = Vec3(-y * std::sin(phi), r, -y * std::cos(phi)) * M_PI;
}

struct SphereShape : ShapeDefaults<SphereShape> {
    static constexpr const char* name = "sphere";
    static constexpr int emitters = 1;  // sampled by the cone it subtends while it stays round
    using Emitter = SphereShape;
    static bool intersect(const double*, const Vec3& o, const Vec3& d, double t0, double t1, double& t, Vec3& n) {
        return intersect_unit_sphere(o, d, t0, t1, t, n);
    }
    static int crossings(const double*, const Vec3& o, const Vec3& d, Crossing* c, bool&) {
        return unit_sphere_crossings(o, d, c);
    }
    static void uv(const double*, const Vec3& p, const Vec3&, double& u, double& v, Vec3& dpdu, Vec3& dpdv) {
        sphere_uv(p, u, v, dpdu, dpdv);
    }
    static Bounds3 world_bounds(const double*, const Affine& a) {
        return around(translation_of(a), [&](int i) { return sphere_half(a, i); });
    }
};

}  // namespace rt
