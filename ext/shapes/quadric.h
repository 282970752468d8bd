// gr.quadric: the general quadric surface
//     f(p) = a x^2 + b y^2 + c z^2 + d xy + e xz + f yz + g x + h y + i z + j = 0
// clipped to an axis-aligned box of its object frame. Drawn alone it is the open surface
// (two-sided, outward normal grad f, pointing to f > 0). As a CSG operand it is the solid
// f <= 0 inside the box, the box's faces closing it.
//
// Parameters (16 doubles): q[0..9] = a..j, q[10..12] = box min, q[13..15] = box max.
#pragma once
#include "math.h"
#include "shapes/crossing.h"
#include "shapes/shape.h"

namespace rt {

constexpr int kQuadricParams = 16;

inline double quadric_value(const double* q, const Vec3& p) {
    return q[0] * p.x * p.x + q[1] * p.y * p.y + q[2] * p.z * p.z + q[3] * p.x * p.y + q[4] * p.x * p.z +
           q[5] * p.y * p.z + q[6] * p.x + q[7] * p.y + q[8] * p.z + q[9];
}

inline Vec3 quadric_gradient(const double* q, const Vec3& p) {
    return {2 * q[0] * p.x + q[3] * p.y + q[4] * p.z + q[6], 2 * q[1] * p.y + q[3] * p.x + q[5] * p.z + q[7],
            2 * q[2] * p.z + q[4] * p.x + q[5] * p.y + q[8]};
}

// f(o + t d) = A t^2 + 2 B t + C.
inline void quadric_along(const double* q, const Vec3& o, const Vec3& d, double& A, double& B, double& C) {
    A = q[0] * d.x * d.x + q[1] * d.y * d.y + q[2] * d.z * d.z + q[3] * d.x * d.y + q[4] * d.x * d.z + q[5] * d.y * d.z;
    B = q[0] * o.x * d.x + q[1] * o.y * d.y + q[2] * o.z * d.z +
        0.5 * (q[3] * (o.x * d.y + o.y * d.x) + q[4] * (o.x * d.z + o.z * d.x) + q[5] * (o.y * d.z + o.z * d.y) +
               q[6] * d.x + q[7] * d.y + q[8] * d.z);
    C = quadric_value(q, o);
}

// The line's interval inside the clip box, with the faces' outward normals.
inline bool quadric_box_interval(const double* q, const Vec3& o, const Vec3& d, double& t0, double& t1, Vec3& n0,
                                 Vec3& n1) {
    t0 = -INFINITY;
    t1 = INFINITY;
    for (int a = 0; a < 3; ++a) {
        double a0, a1, s0, s1;
        if (!slab_interval(o[a], d[a], q[10 + a], q[13 + a], a0, a1, s0, s1)) return false;
        if (a0 > t0) {
            t0 = a0;
            n0 = Vec3(a == 0 ? s0 : 0, a == 1 ? s0 : 0, a == 2 ? s0 : 0);
        }
        if (a1 < t1) {
            t1 = a1;
            n1 = Vec3(a == 0 ? s1 : 0, a == 1 ? s1 : 0, a == 2 ? s1 : 0);
        }
    }
    return t0 <= t1;
}

// Roots of f along the line within the box interval; the line is first moved to the box
// entry so the coefficients do not cancel for a far-away origin.
inline int quadric_roots(const double* q, const Vec3& o, const Vec3& d, double tb0, double tb1, double* roots) {
    Vec3 o2 = o + d * tb0;
    double A, B, C, s0, s1;
    quadric_along(q, o2, d, A, B, C);
    int n = 0;
    int k = solve_quadratic_half(A, B, C, s0, s1);
    double span = tb1 - tb0;
    for (int i = 0; i < k; ++i) {
        double s = i == 0 ? s0 : s1;
        if (s >= 0 && s <= span) roots[n++] = tb0 + s;
    }
    return n;
}

inline bool intersect_quadric(const double* q, const Vec3& o, const Vec3& d, double tmin, double tmax, double& t_hit,
                              Vec3& n_obj) {
    double tb0, tb1;
    Vec3 n0, n1;
    if (!quadric_box_interval(q, o, d, tb0, tb1, n0, n1)) return false;
    double r[2];
    int n = quadric_roots(q, o, d, tb0, tb1, r);
    for (int i = 0; i < n; ++i)
        if (r[i] > tmin && r[i] < tmax) {
            t_hit = r[i];
            n_obj = quadric_gradient(q, o + d * r[i]);
            if (dot(n_obj, n_obj) == 0) n_obj = -d;  // a singular point (a cone's apex)
            return true;
        }
    return false;
}

// The solid f <= 0 inside the box along a line: up to two intervals.
inline int quadric_solid_crossings(const double* q, const Vec3& o, const Vec3& d, Crossing* out) {
    double tb0, tb1;
    Vec3 n0, n1;
    if (!quadric_box_interval(q, o, d, tb0, tb1, n0, n1) || !std::isfinite(tb0) || !std::isfinite(tb1)) return 0;
    double r[2];
    int nr = quadric_roots(q, o, d, tb0, tb1, r);
    // Cut [tb0, tb1] at the roots; keep the pieces where f <= 0 (tested at their middle).
    double cuts[4] = {tb0, 0, 0, 0};
    for (int i = 0; i < nr; ++i) cuts[i + 1] = r[i];
    cuts[nr + 1] = tb1;
    int n = 0;
    for (int i = 0; i <= nr; ++i) {
        double a = cuts[i], b = cuts[i + 1];
        if (!(b > a) || quadric_value(q, o + d * (0.5 * (a + b))) > 0) continue;
        auto normal = [&](double t, bool box_face, const Vec3& face) {
            return box_face ? face : quadric_gradient(q, o + d * t);
        };
        if (n > 0 && out[n - 1].t == a) {
            --n;  // touching pieces merge
        } else {
            out[n++] = {a, normal(a, i == 0, n0), true};
        }
        out[n++] = {b, normal(b, i == nr, n1), false};
    }
    return n;
}

// Projected along the axis the normal leans on most, over the box normalised to [0, 1]:
// (x, y) -> (u, v) on a z-facing part, (x, -z) on a y-facing one, (z, y) on an x-facing
// one. dp/du and dp/dv follow the surface: the surface as a graph over that plane.
inline void quadric_uv(const double* q, const Vec3& p, const Vec3& n, double& u, double& v, Vec3& dpdu, Vec3& dpdv) {
    int w = std::fabs(n.x) >= std::fabs(n.y) ? (std::fabs(n.x) >= std::fabs(n.z) ? 0 : 2)
                                             : (std::fabs(n.y) >= std::fabs(n.z) ? 1 : 2);
    int ua = w == 0 ? 2 : 0, va = w == 1 ? 2 : 1;
    double su = q[13 + ua] - q[10 + ua], sv = q[13 + va] - q[10 + va];
    u = (p[ua] - q[10 + ua]) / su;
    v = (p[va] - q[10 + va]) / sv;
    double sign_v = 1;
    if (w == 1) {
        v = 1 - v;
        sign_v = -1;
    }  // y-facing: read with -z up
    double eu[3] = {0, 0, 0}, ev[3] = {0, 0, 0};
    eu[ua] = su;
    ev[va] = sign_v * sv;
    // Moving along u or v in the plane, the w coordinate follows the surface: dw = -(n.e) / n_w.
    double nw = n[w];
    double nn[3] = {n.x, n.y, n.z};
    eu[w] = -(nn[ua] * eu[ua]) / nw;
    ev[w] = -(nn[va] * ev[va]) / nw;
    dpdu = Vec3(eu[0], eu[1], eu[2]);
    dpdv = Vec3(ev[0], ev[1], ev[2]);
}

struct QuadricShape : ShapeDefaults<QuadricShape> {
    static constexpr const char* name = "quadric";
    static constexpr std::array<const char*, kQuadricParams> params{
        "a", "b", "c", "d", "e", "f", "g", "h", "i", "j", "min_x", "min_y", "min_z", "max_x", "max_y", "max_z"};
    static bool intersect(const double* q, const Vec3& o, const Vec3& d, double t0, double t1, double& t, Vec3& n) {
        return intersect_quadric(q, o, d, t0, t1, t, n);
    }
    static int crossings(const double* q, const Vec3& o, const Vec3& d, Crossing* c, bool&) {
        return quadric_solid_crossings(q, o, d, c);
    }
    static void uv(const double* q, const Vec3& p, const Vec3& n, double& u, double& v, Vec3& dpdu, Vec3& dpdv) {
        quadric_uv(q, p, n, u, v, dpdu, dpdv);
    }
    static void bounds(const double* q, Vec3& lo, Vec3& hi) {  // the clip box
        lo = Vec3(q[10], q[11], q[12]);
        hi = Vec3(q[13], q[14], q[15]);
    }
};

}  // namespace rt
