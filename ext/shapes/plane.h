// gr.plane: the infinite plane y = 0, normal +y. In CSG it is the half-space y <= 0
// (below the plane, the side its normal points away from).
//
// Embree needs finite bounds, so the plane's bounding box in the BVH is the square
// |x|, |z| <= kPlaneExtent of its own frame (and the hit test clips to it too, so the two
// agree): 1e6 units, beyond anything a camera near the scene can resolve (from a height of
// 1 the far edge is 1e-6 radians above the horizon), while Embree's float bounds and the
// double hit test stay exact. It is one primitive of the one BVH like any other.
#pragma once
#include "math.h"
#include "shapes/disc.h"

namespace rt {

constexpr double kPlaneExtent = 1e6;

inline bool intersect_plane(const Vec3& o, const Vec3& d, double tmin, double tmax, double& t_hit, Vec3& n_obj) {
    return intersect_flat(o, d, tmin, tmax, t_hit, n_obj, [](const Vec3& p) {
        return std::fabs(p.x) <= kPlaneExtent && std::fabs(p.z) <= kPlaneExtent;
    });
}

// The half-space y <= 0 along a line: one crossing, or none when the line is parallel
// (then `inside` says whether the whole line is in it).
inline int half_space_crossings(const Vec3& o, const Vec3& d, Crossing* out, bool& inside_at_start) {
    if (d.y == 0) {
        inside_at_start = o.y <= 0;
        return 0;
    }
    double t = -o.y / d.y;
    inside_at_start = d.y > 0;  // coming up from y = -infinity
    out[0] = {t, Vec3(0, 1, 0), d.y < 0};
    return 1;
}

// u = x, v = -z: the texture repeats every unit, read from above with -z up.
inline void plane_uv(const Vec3& p, double& u, double& v, Vec3& dpdu, Vec3& dpdv) {
    u = p.x;
    v = -p.z;
    dpdu = Vec3(1, 0, 0);
    dpdv = Vec3(0, 0, -1);
}

struct PlaneShape : ShapeDefaults<PlaneShape> {
    static constexpr const char* name = "plane";
    static constexpr bool bounded = false;  // a half-space: a line far from its box can be inside it
    static bool intersect(const double*, const Vec3& o, const Vec3& d, double t0, double t1, double& t, Vec3& n) {
        return intersect_plane(o, d, t0, t1, t, n);
    }
    static int crossings(const double*, const Vec3& o, const Vec3& d, Crossing* c, bool& inside) {
        return half_space_crossings(o, d, c, inside);
    }
    static void uv(const double*, const Vec3& p, const Vec3&, double& u, double& v, Vec3& dpdu, Vec3& dpdv) {
        plane_uv(p, u, v, dpdu, dpdv);
    }
    static void bounds(const double*, Vec3& lo, Vec3& hi) {
        lo = Vec3(-kPlaneExtent, 0, -kPlaneExtent);
        hi = Vec3(kPlaneExtent, 0, kPlaneExtent);
    }
    static void csg_bounds(const double*, Vec3& lo, Vec3& hi) {  // the half-space below, clipped
        lo = Vec3(-kPlaneExtent, -kPlaneExtent, -kPlaneExtent);
        hi = Vec3(kPlaneExtent, 0, kPlaneExtent);
    }
};

}  // namespace rt
