// Direct volume rendering (gr.volume, shapes/volume.h, docs/volumes.md): a scalar grid in
// the unit cube of its model frame, shown by emission-absorption ray casting. The grid's
// samples sit on the nodes of a lattice over the cube, sample (i, j, k) at
// (i / (nx - 1), j / (ny - 1), k / (nz - 1)) (an axis of one sample is constant along it),
// and the value between them is trilinear. The transfer function maps a value to a colour c
// and an extinction alpha (per model unit of length), linearly between its control points
// and constant beyond the first and last. Along a ray the volume sends back
// C = integral of T(s) alpha(s) c(s) ds and lets through T = exp(-integral of alpha ds).
//
// Quadrature: the stretch of the ray inside the cube is cut into n = ceil(length / step)
// equal steps (length and step in model units); each step takes its midpoint's colour and
// extinction, front to back: a = 1 - exp(-alpha ds), C += T a c, T *= 1 - a. Early
// termination: once T falls below kVolumeOpaque the ray stops there, T = 0.
#pragma once
#include <algorithm>
#include <cmath>

#include "math.h"
#include "shapes/volume.h"

namespace rt {

constexpr double kVolumeOpaque = 1e-3;    // transmittance below which a ray counts as stopped
constexpr int kVolumeMaxSteps = 1 << 16;  // steps along one ray through one volume at most

// A volume's numbers (VolumeShape's params and tail) by name.
struct VolumeData {
    int nx, ny, nz;
    double step;
    int points;
    const double* values;    // nx * ny * nz, x fastest
    const double* transfer;  // points * {value, r, g, b, alpha}, ascending values
};

inline VolumeData volume_data(const double* q) {
    VolumeData v;
    v.nx = (int)q[0], v.ny = (int)q[1], v.nz = (int)q[2];
    v.step = q[3];
    v.points = (int)q[4];
    v.values = q + kVolumeHeader;
    v.transfer = v.values + (size_t)v.nx * v.ny * v.nz;
    return v;
}

// The lattice cell and fraction along one axis of n samples at x in [0, 1].
inline void volume_split(double x, int n, int& i, double& f) {
    if (n == 1) {
        i = 0, f = 0;
        return;
    }
    const double g = std::clamp(x, 0.0, 1.0) * (n - 1);
    i = std::min((int)g, n - 2);
    f = g - i;
}

// The trilinear value at a point of the cube (clamped to it).
inline double volume_value(const VolumeData& v, const Vec3& p) {
    int i, j, k;
    double fx, fy, fz;
    volume_split(p.x, v.nx, i, fx);
    volume_split(p.y, v.ny, j, fy);
    volume_split(p.z, v.nz, k, fz);
    const int di = v.nx > 1 ? 1 : 0, dj = v.ny > 1 ? v.nx : 0, dk = v.nz > 1 ? v.nx * v.ny : 0;
    const double* c = v.values + (size_t)i + (size_t)v.nx * ((size_t)j + (size_t)v.ny * k);
    auto lerp = [](double a, double b, double t) { return a + (b - a) * t; };
    const double x00 = lerp(c[0], c[di], fx), x10 = lerp(c[dj], c[dj + di], fx);
    const double x01 = lerp(c[dk], c[dk + di], fx), x11 = lerp(c[dk + dj], c[dk + dj + di], fx);
    return lerp(lerp(x00, x10, fy), lerp(x01, x11, fy), fz);
}

// The transfer function at value x: colour and extinction, piecewise linear.
inline void volume_transfer(const VolumeData& v, double x, Vec3& c, double& alpha) {
    const double* t = v.transfer;
    const int n = v.points;
    int k = 0;  // the last point at or below x
    if (x <= t[0]) {
        k = 0;
    } else if (x >= t[5 * (n - 1)]) {
        k = n - 1;
    } else {
        int lo = 0, hi = n - 1;  // t[lo] <= x < t[hi]
        while (hi - lo > 1) {
            const int mid = (lo + hi) / 2;
            (t[5 * mid] <= x ? lo : hi) = mid;
        }
        const double* a = t + 5 * lo;
        const double* b = a + 5;
        const double f = (x - a[0]) / (b[0] - a[0]);
        c = Vec3(a[1] + (b[1] - a[1]) * f, a[2] + (b[2] - a[2]) * f, a[3] + (b[3] - a[3]) * f);
        alpha = a[4] + (b[4] - a[4]) * f;
        return;
    }
    const double* a = t + 5 * k;
    c = Vec3(a[1], a[2], a[3]);
    alpha = a[4];
}

// The ray o + t d (model frame, d not unit) against the cube: its stretch [t0, t1] inside,
// clipped to [lo, hi]; false if none.
inline bool volume_span(const Vec3& o, const Vec3& d, double lo, double hi, double& t0, double& t1) {
    t0 = lo, t1 = hi;
    const double os[3] = {o.x, o.y, o.z}, ds[3] = {d.x, d.y, d.z};
    for (int a = 0; a < 3; ++a) {
        if (ds[a] == 0) {
            if (os[a] < 0 || os[a] > 1) return false;
            continue;
        }
        double ta = (0 - os[a]) / ds[a], tb = (1 - os[a]) / ds[a];
        if (ta > tb) std::swap(ta, tb);
        t0 = std::max(t0, ta), t1 = std::min(t1, tb);
    }
    return t0 < t1;
}

// Composites the volume along o + t d for t in [t0, t1] behind what C and T hold: C gains
// the light it sends back (times T so far), T is multiplied by what it lets through.
// Without emission (a shadow ray) only T is followed.
inline void volume_integrate(const VolumeData& v, const Vec3& o, const Vec3& d, double t0, double t1, bool emission,
                             Vec3& C, double& T) {
    const double len = (t1 - t0) * length(d);  // in model units
    const int n = (int)std::clamp(std::ceil(len / v.step), 1.0, (double)kVolumeMaxSteps);
    const double dt = (t1 - t0) / n, ds = len / n;
    for (int i = 0; i < n && T > 0; ++i) {
        Vec3 c;
        double alpha;
        volume_transfer(v, volume_value(v, o + d * (t0 + (i + 0.5) * dt)), c, alpha);
        if (!(alpha > 0)) continue;
        const double a = 1.0 - std::exp(-alpha * ds);
        if (emission) C += c * (T * a);
        T *= 1.0 - a;
        if (T < kVolumeOpaque) T = 0;
    }
}

}  // namespace rt
