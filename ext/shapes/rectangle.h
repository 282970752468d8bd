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

}  // namespace rt
