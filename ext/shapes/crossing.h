// A point where a ray line crosses a shape's surface. CSG needs every crossing of a solid
// along the whole line (not just the nearest ahead), so each shape can list them.
#pragma once
#include "math.h"

namespace rt {

struct Crossing {
    double t;       // world ray parameter (object rays keep the world t)
    Vec3 n;         // outward object-space normal, not normalised
    bool entering;  // the line goes from outside the solid to inside here
};

// Most crossings any analytic solid has along a line (the torus and the box-clipped
// quadric have four).
constexpr int kMaxCrossings = 4;

// Real roots of a t^2 + 2 b t + c = 0 (note the half b), ascending; returns the count.
// The stable form: q has no cancellation, the roots are q/a and c/q.
inline int solve_quadratic_half(double a, double b, double c, double& t0, double& t1) {
    if (a == 0) {
        if (b == 0) return 0;
        t0 = t1 = -c / (2 * b);
        return 1;
    }
    double disc = b * b - a * c;
    if (disc < 0) return 0;
    double q = -(b + std::copysign(std::sqrt(disc), b));
    t0 = q / a;
    t1 = (q != 0) ? c / q : t0;
    if (t0 > t1) std::swap(t0, t1);
    return 2;
}

// The interval where the line o + t d lies inside the slab lo <= p[axis] <= hi, with the
// outward normal of the face at each end. Returns false if the line misses it.
inline bool slab_interval(double o, double d, double lo, double hi, double& t0, double& t1, double& s0, double& s1) {
    if (d == 0) {
        if (o < lo || o > hi) return false;
        t0 = -INFINITY;
        t1 = INFINITY;
        s0 = s1 = 0;
        return true;
    }
    double inv = 1.0 / d;
    t0 = (lo - o) * inv;
    t1 = (hi - o) * inv;
    s0 = -1;
    s1 = 1;  // travelling +axis: in through the low face, out through the high one
    if (t0 > t1) {
        std::swap(t0, t1);
        std::swap(s0, s1);
    }
    return true;
}

// The first crossing of a list (ascending) with t in (tmin, tmax).
inline bool first_in_range(const Crossing* c, int n, double tmin, double tmax, double& t, Vec3& n_obj) {
    for (int i = 0; i < n; ++i)
        if (c[i].t > tmin && c[i].t < tmax) {
            t = c[i].t;
            n_obj = c[i].n;
            return true;
        }
    return false;
}

}  // namespace rt
