// Heterogeneous media (media/grid.h): the density-scaled coefficients sigma(x) = d(x) sigma
// along a ray, estimated three ways.
//   delta_track     the path tracer's free-flight sampling: tentative collisions against the
//                   majorant mu = d_max(cell) max_c sigma_t,c, each a real scattering or a
//                   null collision (spectral tracking: the two chosen in proportion to the
//                   throughput-weighted sigma_s and sigma_n = mu - sigma_t, each weighted
//                   by sigma / (mu P)); absorption ends nothing, it is the weights' loss.
//   ratio_track     transmittance for next-event estimation: the product over tentative
//                   collisions of 1 - sigma_t(x) / mu, per channel. Unbiased.
//   march_optical   deterministic: the optical depth by the midpoint rule at two steps a
//                   density sample (Whitted's reading; exact for a linear density).
// Random numbers come from TrackRng, a counter hash seeded by the caller from the sample's
// own values, so the same sample draws the same numbers at any thread count.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

#include "math.h"
#include "media/grid.h"
#include "media/medium.h"
#include "sampling/sampler.h"

namespace rt {

struct TrackRng {
    uint32_t seed, k = 0;
    explicit TrackRng(uint32_t s) : seed(mix32(s ^ 0x5bd1e995u)) {}
    // Uniform in [0, 1), 2^-32 apart.
    double next() { return (double)mix32(seed ^ mix32(++k * 0x9e3779b9u)) * (1.0 / 4294967296.0); }
};

// A seed from a ray (its origin and direction's bits, as floats) and a salt.
inline uint32_t ray_seed(const Vec3& o, const Vec3& d, uint32_t salt) {
    const float f[6] = {(float)o.x, (float)o.y, (float)o.z, (float)d.x, (float)d.y, (float)d.z};
    uint32_t b[6];
    std::memcpy(b, f, sizeof b);
    uint32_t h = salt;
    for (uint32_t x : b) h = mix32(h ^ x) + 0x9e3779b9u;
    return h;
}

inline double mean3(const Vec3& v) { return (v.x + v.y + v.z) * (1.0 / 3.0); }
inline Vec3 max0(const Vec3& v) { return {std::max(0.0, v.x), std::max(0.0, v.y), std::max(0.0, v.z)}; }

// The tentative collisions from o along unit d over [t0, t1] against the majorant
// mu = d_max(cell) * smax, the optical depths between them drawn from rng (the first before
// the walk, each next one at a collision before `at` sees it): at(t, mu) for each in turn,
// until it returns false (the walk stops there).
template <class At>
inline void tentative_collisions(const PlacedGrid& g, const Vec3& o, const Vec3& d, double t0, double t1, double smax,
                                 TrackRng& rng, At&& at) {
    double tau = -std::log1p(-rng.next());  // optical depth (against the majorant) to the next collision
    majorant_walk(g, o, d, t0, t1, [&](double ta, double tb, double maj) {
        const double mu = maj * smax;
        if (!(mu > 0)) return true;
        double t = ta;
        for (;;) {
            const double dt = tau / mu;
            if (!(t + dt < tb)) {
                tau -= (tb - t) * mu;
                return true;
            }
            t += dt;
            tau = -std::log1p(-rng.next());
            if (!at(t, mu)) return false;
        }
    });
}

// Delta (spectral) tracking from o along unit d up to tmax (inf: none), the path's
// throughput tp choosing between scattering and null collisions. True: it scatters at t,
// `weight` the throughput's factor there (the phase function still to come). False: it
// reaches tmax (t = tmax) with `weight` the factor there.
inline bool delta_track(const Medium& m, const PlacedGrid& g, const Vec3& o, const Vec3& d, double tmax, const Vec3& tp,
                        TrackRng& rng, double& t_out, Vec3& weight) {
    const Vec3 st = m.sigma_t();
    weight = {1, 1, 1};
    bool scattered = false;
    t_out = tmax;
    tentative_collisions(g, o, d, 0.0, tmax, max_component(st), rng, [&](double t, double mu) {
        const double dens = g.density(o + d * t);
        const Vec3 ss = m.sigma_s * dens, sn = max0(Vec3(mu, mu, mu) - st * dens);
        const Vec3 h = tp * weight;
        const double ps = mean3(ss * h), pn = mean3(sn * h);
        if (!(ps + pn > 0)) {  // nothing left to carry on: absorbed
            weight = {0, 0, 0}, scattered = true, t_out = t;
            return false;
        }
        const double p = ps / (ps + pn);
        if (rng.next() < p) {
            weight *= ss * (1.0 / (mu * p));
            scattered = true, t_out = t;
            return false;
        }
        weight *= sn * (1.0 / (mu * (1.0 - p)));
        return true;
    });
    return scattered;
}

// Ratio tracking: the transmittance from o along unit d over [t0, t1].
inline Vec3 ratio_track(const Medium& m, const PlacedGrid& g, const Vec3& o, const Vec3& d, double t0, double t1,
                        TrackRng& rng) {
    const Vec3 st = m.sigma_t();
    Vec3 tr{1, 1, 1};
    tentative_collisions(g, o, d, t0, t1, max_component(st), rng, [&](double t, double mu) {
        tr *= max0(Vec3(1, 1, 1) - st * (g.density(o + d * t) / mu));
        return max_component(tr) > 0;
    });
    return tr;
}

// The density's integral from o along unit d over [t0, t1] (the optical depth per unit of
// sigma): the midpoint rule, two steps a density sample's spacing along the ray's box.
inline double march_optical(const PlacedGrid& g, const Vec3& o, const Vec3& d, double t0, double t1) {
    const DensityGrid& grid = *g.grid;
    double sum = 0;
    majorant_walk(g, o, d, t0, t1, [&](double ta, double tb, double maj) {
        if (!(maj > 0) || !(tb > ta)) return true;
        // Samples per unit length: two a node spacing along each axis the ray moves in.
        const double rate = 2.0 * (std::fabs(d.x) * std::max(1, grid.nx - 1) / g.size.x +
                                   std::fabs(d.y) * std::max(1, grid.ny - 1) / g.size.y +
                                   std::fabs(d.z) * std::max(1, grid.nz - 1) / g.size.z);
        const int n = std::clamp((int)std::ceil((tb - ta) * rate), 1, 4096);
        const double h = (tb - ta) / n;
        for (int i = 0; i < n; ++i) sum += g.density(o + d * (ta + (i + 0.5) * h)) * h;
        return true;
    });
    return sum;
}

}  // namespace rt
