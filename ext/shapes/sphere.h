// The unit sphere (centre 0, radius 1) in its object frame. gr.sphere and gr.nh_sphere
// both become this shape; an nh_sphere's centre and radius go into its matrix.
#pragma once
#include "math.h"

namespace rt {

// Nearest t in (tmin, tmax) where o + t d meets the unit sphere; d need not be unit
// length (object-space rays keep the world t). Returns false on a miss.
inline bool intersect_unit_sphere(const Vec3& o, const Vec3& d, double tmin, double tmax, double& t_hit,
                                  Vec3& n_obj) {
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

}  // namespace rt
