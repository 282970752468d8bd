// gr.disc: radius 1 in the xz-plane at y = 0, normal +y. A surface, not a solid.
#pragma once
#include "math.h"
#include "shapes/cylinder.h"
#include "shapes/shape.h"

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

// intersect_flat for a world-space ray (o, d) and the shape's object_from_world `inv`:
// only the object y of the origin and direction is needed to find t, and only then the
// object x and z of the point. The world normal (not normalised) is the inverse transpose
// of +y, row 1 of inv. The same hits as moving the ray into the object frame first, with
// a third of the arithmetic for rays that miss the plane's t range (the intersection
// callbacks of a Cornell box's walls run this for nearly every ray).
template <class Inside>
inline bool intersect_flat_world(const Affine& inv, const Vec3& o, const Vec3& d, double tmin, double tmax,
                                 double& t_hit, Vec3& n_world, Inside inside) {
    const auto& m = inv.m;
    double oy = m[1][0] * o.x + m[1][1] * o.y + m[1][2] * o.z + m[1][3];
    double dy = m[1][0] * d.x + m[1][1] * d.y + m[1][2] * d.z;
    if (dy == 0) return false;
    double t = -oy / dy;
    if (!(t > tmin && t < tmax)) return false;
    Vec3 p = o + d * t;
    Vec3 q{m[0][0] * p.x + m[0][1] * p.y + m[0][2] * p.z + m[0][3], 0.0,
           m[2][0] * p.x + m[2][1] * p.y + m[2][2] * p.z + m[2][3]};
    if (!inside(q)) return false;
    t_hit = t;
    n_world = Vec3(m[1][0], m[1][1], m[1][2]);
    return true;
}

// What the unit flat shapes (the disc, the rectangle) share: the part of the plane y = 0
// where S::inside holds, within [-1, 1]^2, normal +y; a surface, not a solid; tested on the
// world ray (intersect_flat_world); planar texture coordinates seen from above with -z up,
// u = (x + 1) / 2, v = (1 - z) / 2 (the whole texture once); an emissive one is one light.
template <class S>
struct FlatShape : ShapeDefaults<S> {
    static constexpr bool solid = false;
    static constexpr bool flat = true;
    static constexpr int emitters = 1;
    using Emitter = S;
    static bool intersect(const double*, const Vec3& o, const Vec3& d, double t0, double t1, double& t, Vec3& n) {
        return intersect_flat(o, d, t0, t1, t, n, S::inside);
    }
    static void uv(const double*, const Vec3& p, const Vec3&, double& u, double& v, Vec3& dpdu, Vec3& dpdv) {
        planar_cap_uv(p, true, u, v, dpdu, dpdv);
    }
    static void bounds(const double*, Vec3& lo, Vec3& hi) {
        lo = Vec3(-1, 0, -1);
        hi = Vec3(1, 0, 1);
    }
};

struct DiscShape : FlatShape<DiscShape> {
    static constexpr const char* name = "disc";
    static bool inside(const Vec3& p) { return p.x * p.x + p.z * p.z <= 1.0; }
    static Bounds3 world_bounds(const double*, const Affine& a) {
        return around(translation_of(a), [&](int i) { return circle_half(a, i); });
    }
};

}  // namespace rt
