// The unit cube [0,1]^3 in its object frame. gr.cube is this shape; a gr.nh_box's corner
// and size go into its matrix.
#pragma once
#include "math.h"
#include "shapes/crossing.h"
#include "shapes/rectangle.h"
#include "shapes/shape.h"

namespace rt {

// Slab test. On a hit, n_obj is the outward normal of the face the ray crosses at t_hit.
// Written with selects rather than branches: which slab is entered last depends on the
// ray, and mispredicted branches were most of this test's cost in a Cornell box.
inline bool intersect_unit_box(const Vec3& o, const Vec3& d, double tmin, double tmax, double& t_hit, Vec3& n_obj) {
    double t_enter = -INFINITY, t_exit = INFINITY;
    int axis_enter = 0, axis_exit = 0;
    double sign_enter = 0, sign_exit = 0;
    for (int a = 0; a < 3; ++a) {
        double oa = o[a], da = d[a];
        if (da == 0.0) {
            if (oa < 0.0 || oa > 1.0) return false;
            continue;
        }
        double inv = 1.0 / da;
        double t0 = (0.0 - oa) * inv, t1 = (1.0 - oa) * inv;
        // Travelling +a the ray enters through the low face (normal -a) and leaves through
        // the high one (normal +a); travelling -a the other way round.
        bool neg = inv < 0;
        double tn = neg ? t1 : t0, tf = neg ? t0 : t1, sn = neg ? 1.0 : -1.0;
        bool later = tn > t_enter, sooner = tf < t_exit;
        t_enter = later ? tn : t_enter;
        axis_enter = later ? a : axis_enter;
        sign_enter = later ? sn : sign_enter;
        t_exit = sooner ? tf : t_exit;
        axis_exit = sooner ? a : axis_exit;
        sign_exit = sooner ? -sn : sign_exit;
    }
    if (t_enter > t_exit) return false;
    bool enter = t_enter > tmin && t_enter < tmax;
    if (!enter && !(t_exit > tmin && t_exit < tmax)) return false;
    t_hit = enter ? t_enter : t_exit;
    int axis = enter ? axis_enter : axis_exit;
    double sign = enter ? sign_enter : sign_exit;
    n_obj = Vec3(axis == 0 ? sign : 0, axis == 1 ? sign : 0, axis == 2 ? sign : 0);
    return true;
}

// Entry and exit of the line o + t d through the unit cube (CSG); returns the count.
inline int unit_box_crossings(const Vec3& o, const Vec3& d, Crossing* out) {
    double t_in = -INFINITY, t_out = INFINITY;
    Vec3 n_in, n_out;
    for (int a = 0; a < 3; ++a) {
        double t0, t1, s0, s1;
        if (!slab_interval(o[a], d[a], 0.0, 1.0, t0, t1, s0, s1)) return 0;
        if (t0 > t_in) {
            t_in = t0;
            n_in = Vec3(a == 0 ? s0 : 0, a == 1 ? s0 : 0, a == 2 ? s0 : 0);
        }
        if (t1 < t_out) {
            t_out = t1;
            n_out = Vec3(a == 0 ? s1 : 0, a == 1 ? s1 : 0, a == 2 ? s1 : 0);
        }
    }
    if (!(t_in <= t_out) || !std::isfinite(t_in)) return 0;
    out[0] = {t_in, n_in, true};
    out[1] = {t_out, n_out, false};
    return 2;
}

// One copy of the texture on every face, upright and unmirrored seen from outside; the
// top face reads with -z up, the bottom with +z up. n is the face's outward normal.
inline void box_uv(const Vec3& p, const Vec3& n, double& u, double& v, Vec3& dpdu, Vec3& dpdv) {
    int axis = std::fabs(n.x) >= std::fabs(n.y) ? (std::fabs(n.x) >= std::fabs(n.z) ? 0 : 2)
                                                : (std::fabs(n.y) >= std::fabs(n.z) ? 1 : 2);
    bool pos = n[axis] > 0;
    switch (axis) {
        case 0:
            u = pos ? 1 - p.z : p.z;
            v = p.y;
            dpdu = Vec3(0, 0, pos ? -1 : 1);
            dpdv = Vec3(0, 1, 0);
            break;
        case 1:
            u = p.x;
            v = pos ? 1 - p.z : p.z;
            dpdu = Vec3(1, 0, 0);
            dpdv = Vec3(0, 0, pos ? -1 : 1);
            break;
        default:
            u = pos ? p.x : 1 - p.x;
            v = p.y;
            dpdu = Vec3(pos ? 1 : -1, 0, 0);
            dpdv = Vec3(0, 1, 0);
            break;
    }
}

// The rectangle (x, z in [-1, 1] at y = 0, normal +y) onto each face of the unit box, its
// normal outward: top, bottom, +x, -x, +z, -z (rows of a 4x4 whose last row is 0 0 0 1).
constexpr double kBoxFaces[6][3][4] = {
    {{0.5, 0, 0, 0.5}, {0, 1, 0, 1}, {0, 0, 0.5, 0.5}},  {{0.5, 0, 0, 0.5}, {0, -1, 0, 0}, {0, 0, -0.5, 0.5}},
    {{0, 1, 0, 1}, {-0.5, 0, 0, 0.5}, {0, 0, 0.5, 0.5}}, {{0, -1, 0, 0}, {0.5, 0, 0, 0.5}, {0, 0, 0.5, 0.5}},
    {{0.5, 0, 0, 0.5}, {0, 0, -0.5, 0.5}, {0, 1, 0, 1}}, {{0.5, 0, 0, 0.5}, {0, 0, 0.5, 0.5}, {0, -1, 0, 0}},
};

struct BoxShape : ShapeDefaults<BoxShape> {
    static constexpr const char* name = "box";  // gr.cube and gr.nh_box
    static constexpr int emitters = 6;          // an emissive box lights as its six faces
    using Emitter = RectangleShape;
    static bool intersect(const double*, const Vec3& o, const Vec3& d, double t0, double t1, double& t, Vec3& n) {
        return intersect_unit_box(o, d, t0, t1, t, n);
    }
    static int crossings(const double*, const Vec3& o, const Vec3& d, Crossing* c, bool&) {
        return unit_box_crossings(o, d, c);
    }
    static void uv(const double*, const Vec3& p, const Vec3& n, double& u, double& v, Vec3& dpdu, Vec3& dpdv) {
        box_uv(p, n, u, v, dpdu, dpdv);
    }
    static void bounds(const double*, Vec3& lo, Vec3& hi) {
        lo = Vec3(0, 0, 0);
        hi = Vec3(1, 1, 1);
    }
    // Face i's rectangle in the world: the 4x4 product summed from its first term, starting
    // at 0 (as the lights were always made, so each face's matrix keeps its bits).
    static Affine emitter(const Affine& w, int i) {
        Affine r;
        for (int a = 0; a < 3; ++a)
            for (int k = 0; k < 4; ++k) {
                double x = 0;
                for (int j = 0; j < 3; ++j) x += w.m[a][j] * kBoxFaces[i][j][k];
                x += w.m[a][3] * (k == 3 ? 1.0 : 0.0);
                r.m[a][k] = x;
            }
        return r;
    }
};

}  // namespace rt
