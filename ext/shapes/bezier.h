// gr.bezier_patch(name, points) and gr.patches(name, file_or_table): bicubic Bezier patches
// (gr-api.md section 4, course notes 29.5), one primitive holding one or more patches.
// Parameters (params): the patch count, then for each patch its entry of kBezierEntry
// numbers: the 16 control points (x, y, z; row by row: P[v][u]), its box (lo, hi), and the
// boxes of its kBezierSplit^2 subpatches (lo, hi each), which raytracer/lua/patches.py
// computes by de Casteljau subdivision (a patch lies in its control points' hull, and so
// does each subpatch in its own).
//
// Exact intersection, no facets: a ray meets the subpatch boxes it passes through, nearest
// first, and in each Newton's method solves for (u, v) where the patch point lies on the
// ray, written as two planes through it (Martin et al. 2000), starting at the subpatch's
// centre. A subpatch is small enough for Newton to converge from there; a converged (u, v)
// is taken anywhere in the patch (a hair past its edges too), so two patches that share an
// edge both answer rays along it: no cracks. The normal and (u, v) are the patch's own.
#pragma once
#include <algorithm>
#include <array>
#include <cmath>

#include "math.h"
#include "shapes/crossing.h"
#include "shapes/shape.h"

namespace rt {

constexpr int kBezierSplit = 4;
constexpr int kBezierEntry = 48 + 6 + 6 * kBezierSplit * kBezierSplit;

// The cubic Bernstein weights at t, and their derivatives.
inline void bernstein(double t, double b[4], double db[4]) {
    const double s = 1 - t;
    b[0] = s * s * s, b[1] = 3 * t * s * s, b[2] = 3 * t * t * s, b[3] = t * t * t;
    db[0] = -3 * s * s, db[1] = 3 * s * s - 6 * t * s, db[2] = 6 * t * s - 3 * t * t, db[3] = 3 * t * t;
}

// The patch point at (u, v) and its partial derivatives.
inline Vec3 bezier_eval(const double* cp, double u, double v, Vec3* pu = nullptr, Vec3* pv = nullptr) {
    double bu[4], dbu[4], bv[4], dbv[4];
    bernstein(u, bu, dbu);
    bernstein(v, bv, dbv);
    Vec3 p(0, 0, 0), du(0, 0, 0), dv(0, 0, 0);
    for (int j = 0; j < 4; ++j)
        for (int i = 0; i < 4; ++i) {
            const double* c = cp + 3 * (4 * j + i);
            const Vec3 q(c[0], c[1], c[2]);
            p = p + q * (bu[i] * bv[j]);
            du = du + q * (dbu[i] * bv[j]);
            dv = dv + q * (bu[i] * dbv[j]);
        }
    if (pu) *pu = du;
    if (pv) *pv = dv;
    return p;
}

// The patch's normal at (u, v): Pu x Pv, or where a row of control points collapses to one
// point (the teapot's lid and bottom), the normal just inside the patch from there.
inline Vec3 bezier_normal(const double* cp, double u, double v) {
    for (int k = 0; k < 4; ++k) {
        Vec3 pu, pv;
        bezier_eval(cp, u, v, &pu, &pv);
        Vec3 n = cross(pu, pv);
        if (dot(n, n) > 1e-24 * (dot(pu, pu) + dot(pv, pv) + 1e-300) * (dot(pu, pu) + dot(pv, pv))) return n;
        u = 0.5 + (u - 0.5) * 0.999, v = 0.5 + (v - 0.5) * 0.999;
    }
    Vec3 pu, pv;
    bezier_eval(cp, u, v, &pu, &pv);
    return cross(pu, pv);
}

inline bool box_span(const double* b, const Vec3& o, const Vec3& d, double tmin, double tmax, double& t0) {
    double lo = tmin, hi = tmax;
    for (int a = 0; a < 3; ++a) {
        double a0, a1, s0, s1;
        if (!slab_interval(o[a], d[a], b[a], b[3 + a], a0, a1, s0, s1)) return false;
        lo = std::max(lo, a0), hi = std::min(hi, a1);
    }
    t0 = lo;
    return lo <= hi;
}

// Newton's method for the point of the patch on the ray, from (u, v): true with t, u, v.
inline bool bezier_newton(const double* cp, const Vec3& o, const Vec3& d, double& u, double& v, double& t) {
    // The ray as two planes n1 . p = e1, n2 . p = e2 through it.
    const Vec3 dn = d / length(d);
    const Vec3 n1 =
        std::fabs(dn.x) > std::fabs(dn.z) ? normalize(Vec3(dn.y, -dn.x, 0)) : normalize(Vec3(0, dn.z, -dn.y));
    const Vec3 n2 = cross(dn, n1);
    const double e1 = dot(n1, o), e2 = dot(n2, o);
    double scale = 0;
    for (int k = 0; k < 48; ++k) scale = std::max(scale, std::fabs(cp[k]));
    const double tol = 1e-10 * (scale + std::fabs(e1) + std::fabs(e2) + 1e-300);
    for (int it = 0; it < 16; ++it) {
        Vec3 pu, pv;
        const Vec3 p = bezier_eval(cp, u, v, &pu, &pv);
        const double f1 = dot(n1, p) - e1, f2 = dot(n2, p) - e2;
        if (std::fabs(f1) < tol && std::fabs(f2) < tol) {
            t = dot(p - o, d) / dot(d, d);
            return true;
        }
        const double j11 = dot(n1, pu), j12 = dot(n1, pv), j21 = dot(n2, pu), j22 = dot(n2, pv);
        const double det = j11 * j22 - j12 * j21;
        if (det == 0 || !std::isfinite(det)) return false;
        double du = (j22 * f1 - j12 * f2) / det, dv = (j11 * f2 - j21 * f1) / det;
        // a step too far leaves the patch's neighbourhood: damp it
        const double big = std::max(std::fabs(du), std::fabs(dv));
        if (big > 0.5) du *= 0.5 / big, dv *= 0.5 / big;
        u -= du, v -= dv;
        if (u < -0.5 || u > 1.5 || v < -0.5 || v > 1.5) return false;
    }
    return false;
}

// The nearest hit of the patches in (tmin, tmax): t, the object-space normal, and the
// patch's (u, v) and index.
inline bool bezier_intersect(const double* q, const Vec3& o, const Vec3& d, double tmin, double tmax, double& t_hit,
                             Vec3& n, double* uv = nullptr, int* which = nullptr) {
    const int count = (int)q[0];
    constexpr double kEdge = 1e-7;  // how far past its edges a patch still answers
    bool found = false;
    for (int p = 0; p < count; ++p) {
        const double* e = q + 1 + (size_t)kBezierEntry * p;
        double t0;
        if (!box_span(e + 48, o, d, tmin, found ? t_hit : tmax, t0)) continue;
        // the subpatches the ray meets, nearest box first
        std::array<std::pair<double, int>, kBezierSplit * kBezierSplit> near;
        int k = 0;
        for (int s = 0; s < kBezierSplit * kBezierSplit; ++s)
            if (box_span(e + 54 + 6 * s, o, d, tmin, found ? t_hit : tmax, t0)) near[k++] = {t0, s};
        std::sort(near.begin(), near.begin() + k);
        for (int i = 0; i < k; ++i) {
            if (found && near[i].first > t_hit) break;
            const int s = near[i].second;
            double u = (s % kBezierSplit + 0.5) / kBezierSplit, v = (s / kBezierSplit + 0.5) / kBezierSplit, t;
            if (!bezier_newton(e, o, d, u, v, t)) continue;
            if (u < -kEdge || u > 1 + kEdge || v < -kEdge || v > 1 + kEdge) continue;
            if (!(t > tmin && t < (found ? t_hit : tmax))) continue;
            u = std::clamp(u, 0.0, 1.0), v = std::clamp(v, 0.0, 1.0);
            found = true;
            t_hit = t;
            n = bezier_normal(e, u, v);
            if (uv) uv[0] = u, uv[1] = v;
            if (which) *which = p;
        }
    }
    return found;
}

struct BezierShape : ShapeDefaults<BezierShape> {
    static constexpr const char* name = "bezier";
    static constexpr std::array<const char*, 1> params{"count"};
    static constexpr const char* tail = "patches";  // kBezierEntry numbers each (see above)
    static constexpr int tail_fields = kBezierEntry;
    static constexpr bool solid = false;  // a surface: it need not bound a volume
    static int param_count(const double* q) { return 1 + kBezierEntry * (int)q[0]; }
    static bool intersect(const double* q, const Vec3& o, const Vec3& d, double t0, double t1, double& t, Vec3& n) {
        return bezier_intersect(q, o, d, t0, t1, t, n);
    }
    // u, v: the patch's own; at p, found again by Newton from the nearest patch point of
    // the ray back along the normal (the shading point is on the surface already).
    static void uv(const double* q, const Vec3& p, const Vec3& n, double& u, double& v, Vec3& dpdu, Vec3& dpdv) {
        double t, st[2] = {0.5, 0.5};
        int which = 0;
        Vec3 nn;
        const Vec3 dir = n * (1.0 / std::max(length(n), 1e-300));
        Vec3 lo, hi;
        bounds(q, lo, hi);
        const double eps = 1e-6 * length(hi - lo) + 1e-300;  // a millionth of the patches' size
        if (!bezier_intersect(q, p + dir * eps, dir * -1.0, 0.0, 2 * eps, t, nn, st, &which)) {
            u = v = 0;
            dpdu = Vec3(1, 0, 0), dpdv = Vec3(0, 1, 0);
            return;
        }
        u = st[0], v = st[1];
        bezier_eval(q + 1 + (size_t)kBezierEntry * which, u, v, &dpdu, &dpdv);
    }
    static void bounds(const double* q, Vec3& lo, Vec3& hi) {
        lo = Vec3(INFINITY, INFINITY, INFINITY), hi = Vec3(-INFINITY, -INFINITY, -INFINITY);
        for (int p = 0, count = (int)q[0]; p < count; ++p) {
            const double* b = q + 1 + (size_t)kBezierEntry * p + 48;
            lo = Vec3(std::min(lo.x, b[0]), std::min(lo.y, b[1]), std::min(lo.z, b[2]));
            hi = Vec3(std::max(hi.x, b[3]), std::max(hi.y, b[4]), std::max(hi.z, b[5]));
        }
    }
};

}  // namespace rt
