// gr.disc: radius 1 in the xz-plane at y = 0, normal +y. A surface, not a solid.
#pragma once
#include "math.h"
#include "shapes/cylinder.h"

namespace rt {

// Where o + t d meets the plane y = 0 (false if parallel).
inline bool plane_y0(const Vec3& o, const Vec3& d, double& t, Vec3& p) {
    if (d.y == 0) return false;
    t = -o.y / d.y;
    p = o + d * t;
    p.y = 0;
    return true;
}

// A hit on the part of the plane y = 0 where inside(p) holds: the disc, the rectangle and
// the (clipped) infinite plane differ only in that test. The normal is +y.
template <class Inside>
inline bool intersect_flat(const Vec3& o, const Vec3& d, double tmin, double tmax, double& t_hit, Vec3& n_obj,
                           Inside inside) {
    double t;
    Vec3 p;
    if (!plane_y0(o, d, t, p) || !(t > tmin && t < tmax) || !inside(p)) return false;
    t_hit = t;
    n_obj = Vec3(0, 1, 0);
    return true;
}

inline bool intersect_disc(const Vec3& o, const Vec3& d, double tmin, double tmax, double& t_hit, Vec3& n_obj) {
    return intersect_flat(o, d, tmin, tmax, t_hit, n_obj, [](const Vec3& p) { return p.x * p.x + p.z * p.z <= 1.0; });
}

// Planar, as seen from above with -z up: u = (x + 1) / 2, v = (1 - z) / 2.
inline void disc_uv(const Vec3& p, double& u, double& v, Vec3& dpdu, Vec3& dpdv) {
    planar_cap_uv(p, true, u, v, dpdu, dpdv);
}

}  // namespace rt
