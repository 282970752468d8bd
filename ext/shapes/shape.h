// What a shape's trait says about it. Each analytic shape's header (shapes/<name>.h) ends
// with `struct <Name>Shape : ShapeDefaults<<Name>Shape> { ... }`, and shapes/registry.h lists the
// traits: that list is the ShapeKind numbering, what _core.shapes shows Python, and every
// switch over kinds (intersection, crossings for CSG, texture coordinates, bounds, area
// lights). A trait hides the defaults it does not want:
//
//   name                    the gr name (gr.<name> in Lua, the kind's name in _core.ShapeKind)
//   params                  names of the doubles each primitive carries (AnalyticSet::params)
//   tail, tail_fields       a variable run of entries after params (a blob's balls), and
//   param_count(q)          the whole count, read from the params (default: params' size)
//   solid                   bounds a volume, so CSG can use it (crossings lists them)
//   bounded                 a line that misses its box never crosses it (not a half-space)
//   flat                    a flat shape tested on the world ray (intersect_flat_world with `inside`)
//   emitters                area lights an emissive one becomes (lights/scene_lights.cpp):
//                           0 none, 1 itself, more: emitter(w, i), each sampled as `Emitter`
//   intersect(q, o, d, tmin, tmax, t, n)   nearest object-space hit, n its outward normal
//   crossings(q, o, d, c, inside)          every crossing of the line, ascending (CSG), at
//                                          most kMaxCrossings; a shape with more (a blob)
//   each_crossing(q, o, d, emit)           hides this instead: emit(t, n, entering) for each
//                                          crossing, ascending; returns `inside` (CSG)
//   uv(q, p, n, u, v, dpdu, dpdv)          texture coordinates and object-space derivatives
//   bounds(q, lo, hi)                      object-space box; csg_bounds(q, lo, hi) in a solid
//   world_bounds(q, world_from_object)     a tight world box (default: the object box's)
#pragma once
#include <array>
#include <cmath>

#include "math.h"
#include "shapes/crossing.h"

namespace rt {

template <class S>
struct ShapeDefaults {
    static constexpr std::array<const char*, 0> params{};
    static constexpr bool solid = true;
    static constexpr bool bounded = true;
    static constexpr bool flat = false;
    static constexpr int emitters = 0;
    // A variable tail after params (its name, and numbers an entry), as a blob's balls:
    // param_count(q) then reads the length from the fixed params.
    static constexpr const char* tail = nullptr;
    static constexpr int tail_fields = 0;
    static int param_count(const double*) { return (int)S::params.size(); }
    static bool inside(const Vec3&) { return false; }
    static Affine emitter(const Affine& world_from_object, int) { return world_from_object; }
    static int crossings(const double*, const Vec3&, const Vec3&, Crossing*, bool&) { return 0; }
    // Every crossing of the line through emit(t, n, entering), ascending; returns whether
    // the line starts inside (a half-space). The default lists S::crossings.
    template <class Emit>
    static bool each_crossing(const double* q, const Vec3& o, const Vec3& d, Emit&& emit) {
        Crossing c[kMaxCrossings];
        bool inside = false;
        const int n = S::crossings(q, o, d, c, inside);
        for (int i = 0; i < n; ++i) emit(c[i].t, c[i].n, c[i].entering);
        return inside;
    }
    static void bounds(const double*, Vec3& lo, Vec3& hi) {
        lo = Vec3(-1, -1, -1);
        hi = Vec3(1, 1, 1);
    }
    static void csg_bounds(const double* q, Vec3& lo, Vec3& hi) { S::bounds(q, lo, hi); }
    static Bounds3 world_bounds(const double* q, const Affine& a) {
        Vec3 lo, hi;
        S::bounds(q, lo, hi);
        return transform_bounds(a, lo, hi);
    }
};

// Tight world boxes for the round shapes (their world_bounds): the box of the 8
// transformed corners of their object box is up to sqrt(3) times wider once rotated, and
// every ray through the excess costs a callback.
// With w = A p + t, a unit circle in the xz-plane spans sqrt(A_i0^2 + A_i2^2) about its
// centre along world axis i, a unit sphere |row i of A|.
inline double circle_half(const Affine& a, int i) { return std::sqrt(a.m[i][0] * a.m[i][0] + a.m[i][2] * a.m[i][2]); }
inline double sphere_half(const Affine& a, int i) {
    return std::sqrt(a.m[i][0] * a.m[i][0] + a.m[i][1] * a.m[i][1] + a.m[i][2] * a.m[i][2]);
}
inline Vec3 translation_of(const Affine& a) { return Vec3(a.m[0][3], a.m[1][3], a.m[2][3]); }
// The box of half-widths half(i) about c.
template <class Half>
inline Bounds3 around(const Vec3& c, Half half) {
    Bounds3 b;
    b.lo = Vec3(c.x - half(0), c.y - half(1), c.z - half(2));
    b.hi = Vec3(c.x + half(0), c.y + half(1), c.z + half(2));
    return b;
}

// The nearest crossing in (tmin, tmax) of a shape that lists its crossings.
template <class Crossings>
inline bool first_crossing(Crossings crossings, double tmin, double tmax, double& t, Vec3& n) {
    Crossing c[kMaxCrossings];
    return first_in_range(c, crossings(c), tmin, tmax, t, n);
}

}  // namespace rt
