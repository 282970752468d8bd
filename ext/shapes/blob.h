// gr.blob(name, entries, threshold): metaballs (gr-api.md section 4, course notes 29.9). Each
// entry i, a skeleton (a point, or a line segment from a_i to b_i) with radius R_i and
// strength s_i, adds Wyvill's drop-off
//     s_i (1 - r^2 / R_i^2)^3   where r, the distance from p to the skeleton, is < R_i,
// to a summed field F; the solid is F > threshold (threshold > 0), the surface F = threshold.
// A negative strength subtracts. Parameters (params): count, threshold, then ax, ay, az,
// bx, by, bz, radius, strength for each entry (a point has a = b).
//
// Exact roots along a ray: r^2 along the line is a quadratic of t wherever the nearest
// skeleton point is one end or the inside of a segment (the line's three pieces for a
// segment, cut where the projection onto it passes an end). The entries' boundaries, cut
// into those pieces, cut the ray into stretches on which the same entries are active in
// the same piece, and on each stretch F(t) - threshold is one polynomial of degree 6 (each
// term is a cubic in a quadratic of t). It is solved by root isolation (shapes/polynomial.h:
// the derivative's roots cut the stretch into monotone pieces), after mapping the stretch
// onto [-1, 1] so the coefficients are of order 1: no thin part missed, no speckle at a
// grazing angle. The field is C^2 across an entry's boundary and across a segment's piece
// boundaries (r^2 is C^1 there and the drop-off flat at r = R), so the cuts make no false
// roots. The normal is the field's gradient (outward: F falls off outward).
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

constexpr int kBlobHeader = 2, kBlobBallFields = 8;

inline int blob_ball_count(const double* params) { return (int)params[0]; }
inline double blob_threshold(const double* params) { return params[1]; }
inline const double* blob_ball(const double* params, int i) { return params + kBlobHeader + kBlobBallFields * i; }

// An entry's skeleton: ends a and b (equal for a point), radius, strength.
struct BlobEntry {
    Vec3 a, b;
    double radius, strength;
    bool point;
};
inline BlobEntry blob_entry(const double* params, int i) {
    const double* q = blob_ball(params, i);
    BlobEntry e{{q[0], q[1], q[2]}, {q[3], q[4], q[5]}, q[6], q[7], false};
    e.point = e.a.x == e.b.x && e.a.y == e.b.y && e.a.z == e.b.z;
    return e;
}

// The skeleton's point nearest p.
inline Vec3 blob_nearest(const BlobEntry& e, const Vec3& p) {
    if (e.point) return e.a;
    Vec3 ab = e.b - e.a;
    double s = std::clamp(dot(p - e.a, ab) / dot(ab, ab), 0.0, 1.0);
    return e.a + ab * s;
}

// The field and its gradient at p.
inline double blob_field(const double* params, const Vec3& p, Vec3* gradient = nullptr) {
    double f = 0;
    Vec3 g(0, 0, 0);
    for (int i = 0, n = blob_ball_count(params); i < n; ++i) {
        const BlobEntry e = blob_entry(params, i);
        Vec3 r = p - blob_nearest(e, p);
        double inv_r2 = 1.0 / (e.radius * e.radius), q = dot(r, r) * inv_r2;
        if (q >= 1) continue;
        double w = 1 - q;
        f += e.strength * w * w * w;
        g = g + r * (-6 * e.strength * w * w * inv_r2);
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

// Bounds: the entries of positive strength hold every point with F > threshold > 0.
inline void blob_bounds(const double* params, Vec3& lo, Vec3& hi) {
    lo = Vec3(INFINITY, INFINITY, INFINITY);
    hi = Vec3(-INFINITY, -INFINITY, -INFINITY);
    for (int i = 0, n = blob_ball_count(params); i < n; ++i) {
        const BlobEntry e = blob_entry(params, i);
        if (!(e.strength > 0)) continue;
        const double r = e.radius;
        lo = Vec3(std::min({lo.x, e.a.x - r, e.b.x - r}), std::min({lo.y, e.a.y - r, e.b.y - r}),
                  std::min({lo.z, e.a.z - r, e.b.z - r}));
        hi = Vec3(std::max({hi.x, e.a.x + r, e.b.x + r}), std::max({hi.y, e.a.y + r, e.b.y + r}),
                  std::max({hi.z, e.a.z + r, e.b.z + r}));
    }
    if (!(lo.x <= hi.x)) lo = hi = Vec3(0, 0, 0);  // no positive ball: an empty solid
}

// Which piece of the line nearest skeleton point at t is in: 0 the end a (or a point), 1
// the inside of the segment, 2 the end b. The projection onto the segment is linear in t.
inline int blob_piece(const BlobEntry& e, const Vec3& o, const Vec3& d, double t) {
    if (e.point) return 0;
    Vec3 ab = e.b - e.a;
    double s = dot(o + d * t - e.a, ab) / dot(ab, ab);
    return s <= 0 ? 0 : (s >= 1 ? 2 : 1);
}

// r^2 / R^2 along the line near t = m, as A u^2 + 2 B u + C in t = m + h u, for piece
// `piece`: from an end, |o + t d - c|^2; from a segment's inside, the same with o - a and
// d less their parts along the segment.
inline void blob_quadratic(const BlobEntry& e, int piece, const Vec3& o, const Vec3& d, double dd, double m, double h,
                           double& A, double& B, double& C) {
    double inv_r2 = 1.0 / (e.radius * e.radius);
    if (piece != 1) {
        Vec3 om = o + d * m - (piece == 0 ? e.a : e.b);
        A = dd * h * h * inv_r2, B = dot(om, d) * h * inv_r2, C = dot(om, om) * inv_r2;
        return;
    }
    Vec3 ab = e.b - e.a;
    double inv_l2 = 1.0 / dot(ab, ab);
    Vec3 om = o + d * m - e.a;
    Vec3 om_perp = om - ab * (dot(om, ab) * inv_l2), d_perp = d - ab * (dot(d, ab) * inv_l2);
    A = dot(d_perp, d_perp) * h * h * inv_r2, B = dot(om_perp, d_perp) * h * inv_r2, C = dot(om_perp, om_perp) * inv_r2;
}

// The t-intervals (within (tmin, tmax)) where the line is inside entry e's reach (r < R), one
// per piece it passes in there: their ends, added to cuts. Returns how many were added.
inline int blob_cuts(const BlobEntry& e, const Vec3& o, const Vec3& d, double dd, double tmin, double tmax,
                     double* cuts) {
    if (e.point) {
        Vec3 oc = o - e.a;
        double t0, t1;
        if (solve_quadratic_half(dd, dot(oc, d), dot(oc, oc) - e.radius * e.radius, t0, t1) < 2 || t1 <= tmin ||
            t0 >= tmax)
            return 0;
        cuts[0] = std::max(t0, tmin);
        cuts[1] = std::min(t1, tmax);
        return 2;
    }
    // The pieces' ends: where the projection onto the segment passes a (s = 0) and b (s = 1).
    Vec3 ab = e.b - e.a;
    double l2 = dot(ab, ab), de = dot(d, ab), s0 = dot(o - e.a, ab);
    double ends[4] = {-INFINITY, -INFINITY, -INFINITY, INFINITY};
    int first = 0, k = 0;
    if (de != 0) {
        double ta = -s0 / de, tb = (l2 - s0) / de;
        ends[1] = std::min(ta, tb), ends[2] = std::max(ta, tb);
    } else {
        first = 2;  // the projection never moves: one piece, the whole line
        ends[2] = -INFINITY;
    }
    for (int p = first; p < 3; ++p) {
        double lo = std::max(ends[p], tmin), hi = std::min(ends[p + 1], tmax);
        if (!(lo < hi)) continue;
        // piece p of the line: before, between and after the ends' projections, in the
        // order the line meets them (a first when de > 0)
        int piece = de == 0 ? blob_piece(e, o, d, 0.0) : (p == 1 ? 1 : ((p == 0) == (de > 0) ? 0 : 2));
        // r^2 - R^2 = A t^2 + 2 B t + C about t = 0 in this piece
        double A, B, C;
        blob_quadratic(e, piece, o, d, dd, 0.0, 1.0, A, B, C);
        double t0, t1;
        if (A > 0) {
            if (solve_quadratic_half(A, B, C - 1, t0, t1) < 2) continue;
        } else if (C < 1) {
            t0 = -INFINITY, t1 = INFINITY;  // along the segment's axis inside its reach
        } else {
            continue;
        }
        t0 = std::max(t0, lo), t1 = std::min(t1, hi);
        if (!(t0 < t1) || !std::isfinite(t0) || !std::isfinite(t1)) continue;
        cuts[k++] = t0;
        cuts[k++] = t1;
    }
    return k;
}

// Every crossing of the surface by the line o + t d with t in (tmin, tmax), ascending,
// passed to emit(t, entering); emit returns false to stop (the nearest hit needs only the
// first). Returns the number emitted.
template <class Emit>
int blob_crossings(const double* params, const Vec3& o, const Vec3& d, double tmin, double tmax, Emit&& emit) {
    const int n = blob_ball_count(params);
    const double threshold = blob_threshold(params);
    // Each entry's intervals along the line: two for a point, up to six ends for a segment.
    constexpr int kStack = 64, kCutsPerEntry = 6;
    double stack_t[kCutsPerEntry * kStack];
    std::vector<double> heap_t;
    double* cuts = stack_t;
    if (n > kStack) {
        heap_t.resize(kCutsPerEntry * (size_t)n);
        cuts = heap_t.data();
    }
    const double dd = dot(d, d);
    int k = 0;
    bool any_positive = false;
    for (int i = 0; i < n; ++i) {
        const BlobEntry e = blob_entry(params, i);
        int added = blob_cuts(e, o, d, dd, tmin, tmax, cuts + k);
        k += added;
        any_positive |= added > 0 && e.strength > 0;
    }
    if (!any_positive) return 0;
    std::sort(cuts, cuts + k);
    int emitted = 0;
    double last = -INFINITY;
    for (int s = 0; s + 1 < k; ++s) {
        double a = cuts[s], z = cuts[s + 1];
        if (!(z > a)) continue;
        // t = m + h u, u in [-1, 1]: each active entry's q(u) = A u^2 + 2 B u + C.
        double m = 0.5 * (a + z), h = 0.5 * (z - a);
        double c[kMaxPolyDegree + 1] = {-threshold, 0, 0, 0, 0, 0, 0};
        bool active = false;
        double most = 0;  // an upper bound of F on the stretch
        for (int i = 0; i < n; ++i) {
            const BlobEntry e = blob_entry(params, i);
            double A, B, C;
            blob_quadratic(e, blob_piece(e, o, d, m), o, d, dd, m, h, A, B, C);
            // The stretch lies wholly inside or outside each entry's reach, in one piece
            // (their ends are cuts): the midpoint (u = 0, q = C) says which.
            if (C >= 1) continue;
            active = true;
            // The most this entry adds anywhere on the stretch: at the least q(u) on [-1, 1].
            if (e.strength > 0) {
                const double u = A > 0 ? std::clamp(-B / A, -1.0, 1.0) : (B > 0 ? -1.0 : 1.0);
                const double w = 1 - std::max(0.0, A * u * u + 2 * B * u + C);
                most += e.strength * w * w * w;
            }
            // (1 - q)^3 with w(u) = 1 - q = (1 - C) - 2 B u - A u^2 =: w0 + w1 u + w2 u^2.
            double w0 = 1 - C, w1 = -2 * B, w2 = -A;
            double w00 = w0 * w0, w11 = w1 * w1, w22 = w2 * w2;
            double st = e.strength;
            c[0] += st * w00 * w0;
            c[1] += st * 3 * w00 * w1;
            c[2] += st * (3 * w00 * w2 + 3 * w0 * w11);
            c[3] += st * (w11 * w1 + 6 * w0 * w1 * w2);
            c[4] += st * (3 * w0 * w22 + 3 * w11 * w2);
            c[5] += st * 3 * w1 * w22;
            c[6] += st * w22 * w2;
        }
        // No root where F stays below the threshold: most stretches a ray passes through
        // only the balls' outer reach, and this skips them without solving.
        if (!active || most < threshold) continue;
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
// entries: a variable tail of 8 numbers each, so param_count reads the count.
struct BlobShape : ShapeDefaults<BlobShape> {
    static constexpr const char* name = "blob";
    static constexpr std::array<const char*, 2> params{"count", "threshold"};
    static constexpr const char* tail = "balls";  // ax, ay, az, bx, by, bz, radius, strength each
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
