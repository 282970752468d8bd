// gr.rectangle: the square x, z in [-1, 1] at y = 0, normal +y (the orientation of the
// classic plane.obj). A surface, not a solid.
#pragma once
#include "math.h"
#include "shapes/disc.h"

namespace rt {

inline bool rectangle_inside(const Vec3& p) { return std::fabs(p.x) <= 1.0 && std::fabs(p.z) <= 1.0; }

inline bool intersect_rectangle(const Vec3& o, const Vec3& d, double tmin, double tmax, double& t_hit, Vec3& n_obj) {
    return intersect_flat(o, d, tmin, tmax, t_hit, n_obj, rectangle_inside);
}

// The whole texture once, seen from above with -z up (as the disc).
inline void rectangle_uv(const Vec3& p, double& u, double& v, Vec3& dpdu, Vec3& dpdv) {
    planar_cap_uv(p, true, u, v, dpdu, dpdv);
}

struct RectangleShape : ShapeDefaults<RectangleShape> {
    static constexpr const char* name = "rectangle";
    static constexpr bool solid = false;
    static constexpr bool flat = true;
    static constexpr int emitters = 1;
    using Emitter = RectangleShape;
    static bool inside(const Vec3& p) { return rectangle_inside(p); }
    static bool intersect(const double*, const Vec3& o, const Vec3& d, double t0, double t1, double& t, Vec3& n) {
        return intersect_rectangle(o, d, t0, t1, t, n);
    }
    static void uv(const double*, const Vec3& p, const Vec3&, double& u, double& v, Vec3& dpdu, Vec3& dpdv) {
        rectangle_uv(p, u, v, dpdu, dpdv);
    }
    static void bounds(const double*, Vec3& lo, Vec3& hi) {
        lo = Vec3(-1, 0, -1);
        hi = Vec3(1, 0, 1);
    }
};

}  // namespace rt
