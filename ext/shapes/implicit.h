// gr.implicit(name, f, {bounds=, resolution=}) and gr.implicit_points: the surface f = 0 of
// a scalar field sampled on a grid (gr-api.md section 4, course notes 29.9), the solid
// where f < 0 inside the grid's box. Between samples the field is trilinear.
// Parameters (params): nx, ny, nz (samples a side, >= 2), the box lo (x, y, z) and hi, then
// the nx * ny * nz samples, x fastest.
//
// Exact roots along a ray: the ray crosses the grid's cells in order (a 3D DDA, Amanatides
// and Woo 1987), and in each cell the trilinear field along the ray is a cubic in t, solved
// by root isolation (shapes/polynomial.h). A trilinear field stays between its cell's
// corner values, so a cell whose corners all have one sign holds no surface and is skipped
// without solving. Where f < 0 reaches the box, the box's face is the surface (a closed
// solid, so a CSG operand). The normal is the trilinear blend of the samples' central
// differences: smooth across cells, as a sampled field's surface should look.
#pragma once
#include <algorithm>
#include <array>
#include <cmath>

#include "math.h"
#include "shapes/crossing.h"
#include "shapes/polynomial.h"
#include "shapes/shape.h"

namespace rt {

constexpr int kImplicitHeader = 9;

struct ImplicitGrid {
    int n[3];
    Vec3 lo, hi, cell;
    const double* v;
    double at(int i, int j, int k) const { return v[i + (size_t)n[0] * (j + (size_t)n[1] * k)]; }
};

inline ImplicitGrid implicit_grid(const double* q) {
    ImplicitGrid g;
    for (int a = 0; a < 3; ++a) g.n[a] = (int)q[a];
    g.lo = Vec3(q[3], q[4], q[5]);
    g.hi = Vec3(q[6], q[7], q[8]);
    g.cell = Vec3((g.hi.x - g.lo.x) / (g.n[0] - 1), (g.hi.y - g.lo.y) / (g.n[1] - 1), (g.hi.z - g.lo.z) / (g.n[2] - 1));
    g.v = q + kImplicitHeader;
    return g;
}

// The central difference of the samples at grid point (i, j, k), per unit of object space
// (one-sided at the grid's faces).
inline Vec3 implicit_point_gradient(const ImplicitGrid& g, int i, int j, int k) {
    const int p[3] = {i, j, k};
    double out[3];
    for (int a = 0; a < 3; ++a) {
        int lo[3] = {i, j, k}, hi[3] = {i, j, k};
        lo[a] = std::max(p[a] - 1, 0);
        hi[a] = std::min(p[a] + 1, g.n[a] - 1);
        out[a] = (g.at(hi[0], hi[1], hi[2]) - g.at(lo[0], lo[1], lo[2])) / ((hi[a] - lo[a]) * g.cell[a]);
    }
    return Vec3(out[0], out[1], out[2]);
}

// The cell holding object point p (its lowest corner c) and p's place in it (f, 0 to 1
// an axis), clamped into the grid.
inline void implicit_cell(const ImplicitGrid& g, const Vec3& p, int c[3], double f[3]) {
    for (int a = 0; a < 3; ++a) {
        double x = (p[a] - g.lo[a]) / g.cell[a];
        c[a] = std::clamp((int)std::floor(x), 0, g.n[a] - 2);
        f[a] = std::clamp(x - c[a], 0.0, 1.0);
    }
}

// The smooth outward normal at object point p (the field grows outward).
inline Vec3 implicit_normal(const ImplicitGrid& g, const Vec3& p) {
    int c[3];
    double f[3];
    implicit_cell(g, p, c, f);
    Vec3 n(0, 0, 0);
    for (int corner = 0; corner < 8; ++corner) {
        int dx = corner & 1, dy = (corner >> 1) & 1, dz = corner >> 2;
        double w = (dx ? f[0] : 1 - f[0]) * (dy ? f[1] : 1 - f[1]) * (dz ? f[2] : 1 - f[2]);
        n = n + implicit_point_gradient(g, c[0] + dx, c[1] + dy, c[2] + dz) * w;
    }
    return n;
}

// The trilinear field at object point p, inside the box.
inline double implicit_value(const ImplicitGrid& g, const Vec3& p) {
    int c[3];
    double f[3];
    implicit_cell(g, p, c, f);
    double v = 0;
    for (int corner = 0; corner < 8; ++corner) {
        int dx = corner & 1, dy = (corner >> 1) & 1, dz = corner >> 2;
        v += (dx ? f[0] : 1 - f[0]) * (dy ? f[1] : 1 - f[1]) * (dz ? f[2] : 1 - f[2]) *
             g.at(c[0] + dx, c[1] + dy, c[2] + dz);
    }
    return v;
}

// Every crossing of the surface by the line o + t d with t in (tmin, tmax), ascending, to
// emit(t, n, entering) (n the outward normal); emit returns false to stop. Returns whether
// it stopped early.
template <class Emit>
bool implicit_crossings(const double* q, const Vec3& o, const Vec3& d, double tmin, double tmax, Emit&& emit) {
    const ImplicitGrid g = implicit_grid(q);
    // The line in grid coordinates (a unit a cell, the first sample at 0): the same t.
    double go[3], gd[3];
    double t0 = tmin, t1 = tmax;
    int enter_axis = -1, exit_axis = -1;
    for (int a = 0; a < 3; ++a) {
        go[a] = (o[a] - g.lo[a]) / g.cell[a];
        gd[a] = d[a] / g.cell[a];
        double a0, a1, s0, s1;
        if (!slab_interval(go[a], gd[a], 0, g.n[a] - 1, a0, a1, s0, s1)) return false;
        if (a0 > t0) t0 = a0, enter_axis = a;
        if (a1 < t1) t1 = a1, exit_axis = a;
    }
    if (!(t0 < t1)) return false;
    auto face = [](int a, double side) { return Vec3(a == 0 ? side : 0, a == 1 ? side : 0, a == 2 ? side : 0); };
    // Where the box's face is the surface: entering the box where the field is negative.
    if (enter_axis >= 0 && implicit_value(g, o + d * t0) < 0)
        if (!emit(t0, face(enter_axis, gd[enter_axis] > 0 ? -1 : 1), true)) return true;
    // The DDA over cells, from the cell at t0.
    int cell[3], step[3];
    double next[3], delta[3];
    for (int a = 0; a < 3; ++a) {
        double x = go[a] + gd[a] * t0;
        cell[a] = std::clamp((int)std::floor(x), 0, g.n[a] - 2);
        step[a] = gd[a] > 0 ? 1 : (gd[a] < 0 ? -1 : 0);
        delta[a] = step[a] ? std::fabs(1.0 / gd[a]) : INFINITY;
        next[a] = step[a] > 0 ? (cell[a] + 1 - go[a]) / gd[a] : (step[a] < 0 ? (cell[a] - go[a]) / gd[a] : INFINITY);
    }
    double ta = t0, last = -INFINITY;
    while (ta < t1) {
        const int a = next[0] < next[1] ? (next[0] < next[2] ? 0 : 2) : (next[1] < next[2] ? 1 : 2);
        const double tb = std::min(next[a], t1);
        double c8[8], lo = INFINITY, hi = -INFINITY;
        for (int corner = 0; corner < 8; ++corner) {
            c8[corner] = g.at(cell[0] + (corner & 1), cell[1] + ((corner >> 1) & 1), cell[2] + (corner >> 2));
            lo = std::min(lo, c8[corner]), hi = std::max(hi, c8[corner]);
        }
        if (lo <= 0 && hi >= 0 && tb > ta) {
            // The field along the ray in this cell as a cubic in s = t - ta: each corner's
            // weight is a product of three linear factors (A + B s).
            double A[3][2], B[3][2];
            for (int k = 0; k < 3; ++k) {
                double x = go[k] + gd[k] * ta - cell[k];
                A[k][1] = x, B[k][1] = gd[k];
                A[k][0] = 1 - x, B[k][0] = -gd[k];
            }
            double c[4] = {0, 0, 0, 0};
            for (int corner = 0; corner < 8; ++corner) {
                const int b[3] = {corner & 1, (corner >> 1) & 1, corner >> 2};
                const double a0 = A[0][b[0]], b0 = B[0][b[0]], a1 = A[1][b[1]], b1 = B[1][b[1]];
                const double a2 = A[2][b[2]], b2 = B[2][b[2]], v = c8[corner];
                c[0] += v * a0 * a1 * a2;
                c[1] += v * (b0 * a1 * a2 + a0 * b1 * a2 + a0 * a1 * b2);
                c[2] += v * (b0 * b1 * a2 + b0 * a1 * b2 + a0 * b1 * b2);
                c[3] += v * b0 * b1 * b2;
            }
            int deg = 3;
            const double scale = std::max({std::fabs(c[0]), std::fabs(c[1]), std::fabs(c[2]), std::fabs(c[3])});
            while (deg > 0 && std::fabs(c[deg]) <= 1e-14 * scale) --deg;
            double roots[3];
            const int nroots = deg > 0 ? poly_roots(c, deg, 0.0, tb - ta, roots) : 0;
            for (int r = 0; r < nroots; ++r) {
                const double t = ta + roots[r];
                const double slope = c[1] + roots[r] * (2 * c[2] + roots[r] * 3 * c[3]);
                // a tangent root touches without crossing; one on a face shared by two cells
                // is found in both
                if (slope == 0 || !(t > tmin && t < tmax) || t <= last) continue;
                last = t;
                if (!emit(t, implicit_normal(g, o + d * t), slope < 0)) return true;  // f falling: entering
            }
        }
        if (next[a] >= t1) break;
        ta = next[a];
        cell[a] += step[a];
        next[a] += delta[a];
        if (cell[a] < 0 || cell[a] > g.n[a] - 2) break;
    }
    // Leaving the box where the field is negative: the box's face again.
    if (exit_axis >= 0 && implicit_value(g, o + d * t1) < 0)
        if (!emit(t1, face(exit_axis, gd[exit_axis] > 0 ? 1 : -1), false)) return true;
    return false;
}

struct ImplicitShape : ShapeDefaults<ImplicitShape> {
    static constexpr const char* name = "implicit";
    static constexpr std::array<const char*, 9> params{"nx",    "ny",    "nz",    "min_x", "min_y",
                                                       "min_z", "max_x", "max_y", "max_z"};
    static constexpr const char* tail = "samples";  // one number each, x fastest
    static constexpr int tail_fields = 1;
    static int param_count(const double* q) { return kImplicitHeader + (int)(q[0] * q[1] * q[2]); }
    static bool intersect(const double* q, const Vec3& o, const Vec3& d, double t0, double t1, double& t, Vec3& n) {
        return implicit_crossings(q, o, d, t0, t1, [&](double th, const Vec3& nh, bool) {
            t = th, n = nh;
            return false;
        });
    }
    template <class Emit>
    static bool each_crossing(const double* q, const Vec3& o, const Vec3& d, Emit&& emit) {
        implicit_crossings(q, o, d, -INFINITY, INFINITY, [&](double t, const Vec3& n, bool entering) {
            emit(t, n, entering);
            return true;
        });
        return false;  // the line comes from outside the box
    }
    // u, v: the point's place across the box in x and y.
    static void uv(const double* q, const Vec3& p, const Vec3&, double& u, double& v, Vec3& dpdu, Vec3& dpdv) {
        const ImplicitGrid g = implicit_grid(q);
        const Vec3 size = g.hi - g.lo;
        u = (p.x - g.lo.x) / size.x, v = (p.y - g.lo.y) / size.y;
        dpdu = Vec3(size.x, 0, 0), dpdv = Vec3(0, size.y, 0);
    }
    static void bounds(const double* q, Vec3& lo, Vec3& hi) {
        lo = Vec3(q[3], q[4], q[5]);
        hi = Vec3(q[6], q[7], q[8]);
    }
};

}  // namespace rt
