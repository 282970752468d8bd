// gr.blob(name, balls, threshold): metaballs (gr-api.md section 4, course notes 29.9). Each
// ball i (centre c_i, radius R_i, strength s_i) adds Wyvill's drop-off
//     s_i (1 - |p - c_i|^2 / R_i^2)^3   where |p - c_i| < R_i, nothing outside,
// to a summed field F; the solid is F > threshold (threshold > 0), the surface F = threshold.
// A negative strength subtracts. Parameters (params): count, threshold, then cx, cy, cz,
// radius, strength for each ball.
//
// Exact roots along a ray: the ball boundaries cut the ray into stretches on which the same
// balls are active, and on each stretch F(t) - threshold is one polynomial of degree 6 (each
// term is a cubic in a quadratic of t). It is solved by root isolation (shapes/polynomial.h:
// the derivative's roots cut the stretch into monotone pieces), after mapping the stretch
// onto [-1, 1] so the coefficients are of order 1: no thin part missed, no speckle at a
// grazing angle. The field is C^2 across a ball's boundary, so the cuts make no false roots.
// The normal is the field's gradient (outward: F falls off outward).
#pragma once
#include <algorithm>
#include <cmath>
#include <vector>

#include "math.h"
#include "shapes/crossing.h"
#include "shapes/polynomial.h"
#include "shapes/shape.h"
#include "shapes/sphere.h"

namespace rt {

constexpr int kBlobHeader = 2, kBlobBallFields = 5;

inline int blob_ball_count(const double* params) { return (int)params[0]; }
inline double blob_threshold(const double* params) { return params[1]; }
inline const double* blob_ball(const double* params, int i) { return params + kBlobHeader + kBlobBallFields * i; }

// The field and its gradient at p.
inline double blob_field(const double* params, const Vec3& p, Vec3* gradient = nullptr) {
    double f = 0;
    Vec3 g(0, 0, 0);
    for (int i = 0, n = blob_ball_count(params); i < n; ++i) {
        const double* b = blob_ball(params, i);
        Vec3 r = p - Vec3(b[0], b[1], b[2]);
        double inv_r2 = 1.0 / (b[3] * b[3]), q = dot(r, r) * inv_r2;
        if (q >= 1) continue;
        double w = 1 - q;
        f += b[4] * w * w * w;
        g = g + r * (-6 * b[4] * w * w * inv_r2);
    }
    if (gradient) *gradient = g;
    return f;
}

// Outward normal (not normalised) at a surface point: minus the gradient.
inline Vec3 blob_normal(const double* params, const Vec3& p) {
    Vec3 g;
    blob_field(params, p, &g);
    return g * -1.0;
}

// Bounds: the balls of positive strength hold every point with F > threshold > 0.
inline void blob_bounds(const double* params, Vec3& lo, Vec3& hi) {
    lo = Vec3(INFINITY, INFINITY, INFINITY);
    hi = Vec3(-INFINITY, -INFINITY, -INFINITY);
    for (int i = 0, n = blob_ball_count(params); i < n; ++i) {
        const double* b = blob_ball(params, i);
        if (!(b[4] > 0)) continue;
        lo = Vec3(std::min(lo.x, b[0] - b[3]), std::min(lo.y, b[1] - b[3]), std::min(lo.z, b[2] - b[3]));
        hi = Vec3(std::max(hi.x, b[0] + b[3]), std::max(hi.y, b[1] + b[3]), std::max(hi.z, b[2] + b[3]));
    }
    if (!(lo.x <= hi.x)) lo = hi = Vec3(0, 0, 0);  // no positive ball: an empty solid
}

// Every crossing of the surface by the line o + t d with t in (tmin, tmax), ascending,
// passed to emit(t, entering); emit returns false to stop (the nearest hit needs only the
// first). Returns the number emitted.
template <class Emit>
int blob_crossings(const double* params, const Vec3& o, const Vec3& d, double tmin, double tmax, Emit&& emit) {
    const int n = blob_ball_count(params);
    const double threshold = blob_threshold(params);
    // Each ball's interval along the line, from |o + t d - c|^2 = R^2 (half-b form).
    constexpr int kStack = 64;
    double stack_t[2 * kStack];
    std::vector<double> heap_t;
    double* cuts = stack_t;
    if (n > kStack) {
        heap_t.resize(2 * (size_t)n);
        cuts = heap_t.data();
    }
    const double dd = dot(d, d);
    int k = 0;
    bool any_positive = false;
    for (int i = 0; i < n; ++i) {
        const double* b = blob_ball(params, i);
        Vec3 oc = o - Vec3(b[0], b[1], b[2]);
        double t0, t1;
        if (solve_quadratic_half(dd, dot(oc, d), dot(oc, oc) - b[3] * b[3], t0, t1) < 2 || t1 <= tmin || t0 >= tmax)
            continue;
        cuts[k++] = std::max(t0, tmin);
        cuts[k++] = std::min(t1, tmax);
        any_positive |= b[4] > 0;
    }
    if (!any_positive) return 0;
    std::sort(cuts, cuts + k);
    int emitted = 0;
    double last = -INFINITY;
    for (int s = 0; s + 1 < k; ++s) {
        double a = cuts[s], z = cuts[s + 1];
        if (!(z > a)) continue;
        // t = m + h u, u in [-1, 1]: each active ball's q(u) = A u^2 + 2 B u + C.
        double m = 0.5 * (a + z), h = 0.5 * (z - a);
        double c[kMaxPolyDegree + 1] = {-threshold, 0, 0, 0, 0, 0, 0};
        bool active = false;
        for (int i = 0; i < n; ++i) {
            const double* b = blob_ball(params, i);
            double inv_r2 = 1.0 / (b[3] * b[3]);
            Vec3 om = o + d * m - Vec3(b[0], b[1], b[2]);
            double A = dd * h * h * inv_r2, B = dot(om, d) * h * inv_r2, C = dot(om, om) * inv_r2;
            // The stretch lies wholly inside or outside each ball (their ends are cuts): the
            // midpoint (u = 0, q = C) says which.
            if (C >= 1) continue;
            active = true;
            // (1 - q)^3 with w(u) = 1 - q = (1 - C) - 2 B u - A u^2 =: w0 + w1 u + w2 u^2.
            double w0 = 1 - C, w1 = -2 * B, w2 = -A;
            double w00 = w0 * w0, w11 = w1 * w1, w22 = w2 * w2;
            double s = b[4];
            c[0] += s * w00 * w0;
            c[1] += s * 3 * w00 * w1;
            c[2] += s * (3 * w00 * w2 + 3 * w0 * w11);
            c[3] += s * (w11 * w1 + 6 * w0 * w1 * w2);
            c[4] += s * (3 * w0 * w22 + 3 * w11 * w2);
            c[5] += s * 3 * w1 * w22;
            c[6] += s * w22 * w2;
        }
        if (!active) continue;
        int deg = kMaxPolyDegree;
        double scale = 0;
        for (double v : c) scale = std::max(scale, std::fabs(v));
        while (deg > 0 && std::fabs(c[deg]) <= 1e-14 * scale) --deg;
        if (deg == 0) continue;
        double u[kMaxPolyDegree];
        int roots = poly_roots(c, deg, -1.0, 1.0, u);
        double dc[kMaxPolyDegree];
        for (int i = 0; i < deg; ++i) dc[i] = (i + 1) * c[i + 1];
        for (int r = 0; r < roots; ++r) {
            double t = m + h * u[r];
            double slope = poly_eval(dc, deg - 1, u[r]);
            // A tangent root (slope 0) touches the surface without crossing it.
            if (slope == 0 || !(t > tmin && t < tmax) || t <= last) continue;
            last = t;
            ++emitted;
            if (!emit(t, slope > 0)) return emitted;  // F - threshold rising: entering
        }
    }
    return emitted;
}

// Nearest crossing in (tmin, tmax) and its outward normal.
inline bool intersect_blob(const double* params, const Vec3& o, const Vec3& d, double tmin, double tmax, double& t_hit,
                           Vec3& n_obj) {
    bool found = false;
    blob_crossings(params, o, d, tmin, tmax, [&](double t, bool) {
        t_hit = t;
        found = true;
        return false;
    });
    if (found) n_obj = blob_normal(params, o + d * t_hit);
    return found;
}

// u, v as the sphere's (shapes/sphere.h), of the direction from the bounds' centre to p.
inline void blob_uv(const double* params, const Vec3& p, double& u, double& v, Vec3& dpdu, Vec3& dpdv) {
    Vec3 lo, hi;
    blob_bounds(params, lo, hi);
    Vec3 r = p - (lo + hi) * 0.5;
    double len = std::max(length(r), 1e-300);
    sphere_uv(r / len, u, v, dpdu, dpdv);
    dpdu = dpdu * len;
    dpdv = dpdv * len;
}

// The registry's trait (shapes/shape.h). Its parameters are count and threshold, then the
// balls: a variable tail of 5 numbers a ball, so param_count reads the count.
struct BlobShape : ShapeDefaults<BlobShape> {
    static constexpr const char* name = "blob";
    static constexpr std::array<const char*, 2> params{"count", "threshold"};
    static constexpr const char* tail = "balls";  // cx, cy, cz, radius, strength each
    static constexpr int tail_fields = kBlobBallFields;
    // A solid, so a CSG operand: it has up to six crossings a stretch of the ray (more than
    // the kMaxCrossings that crossings lists), so it emits them one by one instead.
    static int param_count(const double* q) { return kBlobHeader + kBlobBallFields * blob_ball_count(q); }
    static bool intersect(const double* q, const Vec3& o, const Vec3& d, double t0, double t1, double& t, Vec3& n) {
        return intersect_blob(q, o, d, t0, t1, t, n);
    }
    template <class Emit>
    static bool each_crossing(const double* q, const Vec3& o, const Vec3& d, Emit&& emit) {
        blob_crossings(q, o, d, -INFINITY, INFINITY, [&](double t, bool entering) {
            emit(t, blob_normal(q, o + d * t), entering);
            return true;
        });
        return false;  // the line comes from far away: outside
    }
    static void uv(const double* q, const Vec3& p, const Vec3&, double& u, double& v, Vec3& dpdu, Vec3& dpdv) {
        blob_uv(q, p, u, v, dpdu, dpdv);
    }
    static void bounds(const double* q, Vec3& lo, Vec3& hi) { blob_bounds(q, lo, hi); }
};

}  // namespace rt
