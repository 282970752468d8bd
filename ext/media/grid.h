// A heterogeneous medium's density (gr.medium{density=grid}, gr-api.md section 4): a grid of
// nx * ny * nz values >= 0, x fastest, that scales the medium's coefficients. Its samples
// sit on the nodes of a regular lattice over the box it fills (the world bounding box of
// the medium's solid: Scene::solid_box): sample (i, j, k) at box coordinates
// (i / (nx - 1), j / (ny - 1), k / (nz - 1)) (an axis of one sample is constant along it),
// and the density between them is trilinear; outside the box it is 0.
//
// A coarse majorant grid (kMajorantCell samples a cell along each axis) holds the largest
// density of each of its cells, which bounds the trilinear interpolant there: delta and
// ratio tracking (media/tracking.h) draw tentative collisions against it, cell by cell.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "math.h"

namespace rt {

constexpr int kMajorantCell = 4;  // density samples (intervals) along each axis of a majorant cell

struct DensityGrid {
    int nx = 1, ny = 1, nz = 1;
    std::vector<float> values;  // nx * ny * nz, x fastest
    int mx = 1, my = 1, mz = 1;
    std::vector<float> majorant;  // mx * my * mz, x fastest
    float max_value = 0;

    float at(int i, int j, int k) const { return values[(size_t)i + (size_t)nx * ((size_t)j + (size_t)ny * k)]; }

    // Sets the majorant grid from the values (after they are filled in).
    void prepare() {
        auto cells = [](int n) { return std::max(1, (n - 1 + kMajorantCell - 1) / kMajorantCell); };
        mx = cells(nx), my = cells(ny), mz = cells(nz);
        majorant.assign((size_t)mx * my * mz, 0.0f);
        max_value = 0;
        for (int k = 0; k < nz; ++k)
            for (int j = 0; j < ny; ++j)
                for (int i = 0; i < nx; ++i) {
                    const float v = at(i, j, k);
                    max_value = std::max(max_value, v);
                    // Node i is a corner of the intervals i - 1 and i, which lie in these cells.
                    auto range = [](int i, int n, int m, int& lo, int& hi) {
                        lo = std::clamp((i - 1) / kMajorantCell, 0, m - 1);
                        hi = std::clamp(i / kMajorantCell, 0, m - 1);
                        if (n == 1) lo = hi = 0;
                    };
                    int i0, i1, j0, j1, k0, k1;
                    range(i, nx, mx, i0, i1);
                    range(j, ny, my, j0, j1);
                    range(k, nz, mz, k0, k1);
                    for (int c = k0; c <= k1; ++c)
                        for (int b = j0; b <= j1; ++b)
                            for (int a = i0; a <= i1; ++a) {
                                float& m = majorant[(size_t)a + (size_t)mx * ((size_t)b + (size_t)my * c)];
                                m = std::max(m, v);
                            }
                }
    }

    // The trilinear density at box coordinates u (each in [0, 1]; 0 outside).
    double density(const Vec3& u) const {
        if (!(u.x >= 0 && u.x <= 1 && u.y >= 0 && u.y <= 1 && u.z >= 0 && u.z <= 1)) return 0.0;
        auto split = [](double x, int n, int& i, double& f) {
            if (n == 1) {
                i = 0, f = 0;
                return;
            }
            const double g = x * (n - 1);
            i = std::min((int)g, n - 2);
            f = g - i;
        };
        int i, j, k;
        double fx, fy, fz;
        split(u.x, nx, i, fx);
        split(u.y, ny, j, fy);
        split(u.z, nz, k, fz);
        const int i1 = std::min(i + 1, nx - 1), j1 = std::min(j + 1, ny - 1), k1 = std::min(k + 1, nz - 1);
        auto lerp = [](double a, double b, double t) { return a + (b - a) * t; };
        const double c00 = lerp(at(i, j, k), at(i1, j, k), fx), c10 = lerp(at(i, j1, k), at(i1, j1, k), fx);
        const double c01 = lerp(at(i, j, k1), at(i1, j, k1), fx), c11 = lerp(at(i, j1, k1), at(i1, j1, k1), fx);
        return lerp(lerp(c00, c10, fy), lerp(c01, c11, fy), fz);
    }
    // The majorant cell's bound at its integer coordinates.
    double cell_majorant(int a, int b, int c) const {
        return majorant[(size_t)a + (size_t)mx * ((size_t)b + (size_t)my * c)];
    }
};

// A grid placed in the world: the box it fills.
struct PlacedGrid {
    const DensityGrid* grid;
    Vec3 lo, size;  // the box's low corner and extent (each > 0)
    Vec3 unit(const Vec3& p) const { return {(p.x - lo.x) / size.x, (p.y - lo.y) / size.y, (p.z - lo.z) / size.z}; }
    double density(const Vec3& p) const { return grid->density(unit(p)); }
};

// The majorant cells a ray o + t d crosses for t in [t0, t1], in order: a 3D DDA (Amanatides
// and Woo) over the box's majorant grid. visit(ta, tb, majorant) for each stretch, which
// returns false to stop. The stretches outside the box are not visited (density 0).
template <class F>
void majorant_walk(const PlacedGrid& g, const Vec3& o, const Vec3& d, double t0, double t1, F&& visit) {
    const Vec3 uo = g.unit(o), ud{d.x / g.size.x, d.y / g.size.y, d.z / g.size.z};
    // Clip to the unit box.
    double lo = t0, hi = t1;
    const double uoa[3] = {uo.x, uo.y, uo.z}, uda[3] = {ud.x, ud.y, ud.z};
    for (int a = 0; a < 3; ++a) {
        if (uda[a] == 0) {
            if (uoa[a] < 0 || uoa[a] > 1) return;
            continue;
        }
        double ta = (0 - uoa[a]) / uda[a], tb = (1 - uoa[a]) / uda[a];
        if (ta > tb) std::swap(ta, tb);
        lo = std::max(lo, ta), hi = std::min(hi, tb);
    }
    if (!(lo < hi)) return;
    const DensityGrid& grid = *g.grid;
    const int n[3] = {grid.mx, grid.my, grid.mz};
    int cell[3], step[3];
    double next[3], delta[3];
    for (int a = 0; a < 3; ++a) {
        // The cell where the clipped ray starts (found at its start, nudged inside).
        const double x = std::clamp(uoa[a] + uda[a] * lo, 0.0, 1.0);
        cell[a] = std::clamp((int)(x * n[a]), 0, n[a] - 1);
        if (uda[a] > 0) {
            step[a] = 1, delta[a] = 1.0 / (n[a] * uda[a]);
            next[a] = ((double)(cell[a] + 1) / n[a] - uoa[a]) / uda[a];
        } else if (uda[a] < 0) {
            step[a] = -1, delta[a] = -1.0 / (n[a] * uda[a]);
            next[a] = ((double)cell[a] / n[a] - uoa[a]) / uda[a];
        } else {
            step[a] = 0, delta[a] = INFINITY, next[a] = INFINITY;
        }
    }
    double t = lo;
    while (t < hi) {
        const int a = next[0] < next[1] ? (next[0] < next[2] ? 0 : 2) : (next[1] < next[2] ? 1 : 2);
        const double tb = std::min(hi, std::max(t, next[a]));
        if (!visit(t, tb, grid.cell_majorant(cell[0], cell[1], cell[2]))) return;
        t = tb;
        cell[a] += step[a];
        if (cell[a] < 0 || cell[a] >= n[a]) return;
        next[a] += delta[a];
    }
}

}  // namespace rt
