// Participating media (gr.medium, gr-api.md section 4): a homogeneous medium's
// coefficients, the Henyey-Greenstein phase function, free-flight distance sampling and
// transmittance. The integrators' driver (integrators/driver.h) finds the medium a ray
// travels in from its media stack (the inside of the innermost solid it entered, or the
// scene's fog); path.cpp samples it, the others absorb by it.
#pragma once
#include <algorithm>
#include <cmath>
#include <memory>

#include "math.h"
#include "media/grid.h"

namespace rt {

struct Medium {
    // The defaults are gr.medium{}'s (_core.Medium, bindings/scene.cpp): a medium of nothing.
    Vec3 sigma_a{0, 0, 0};  // absorption coefficient per scene unit, linear RGB
    Vec3 sigma_s{0, 0, 0};  // scattering coefficient per scene unit
    double g = 0;           // Henyey-Greenstein asymmetry in (-1, 1): > 0 scatters forward
    // A heterogeneous medium's density (media/grid.h), which scales sigma_a and sigma_s
    // over its solid's box (Scene::placed_grid); null: homogeneous.
    std::shared_ptr<const DensityGrid> density;
    Vec3 sigma_t() const { return sigma_a + sigma_s; }
};

// exp(-sigma t) per channel; a channel with no extinction stays 1 even for t = inf.
inline Vec3 transmittance(const Vec3& sigma, double t) {
    auto f = [t](double s) { return s > 0 ? std::exp(-s * t) : 1.0; };
    return {f(sigma.x), f(sigma.y), f(sigma.z)};
}

// The Henyey-Greenstein phase function of the angle between the direction light travelled
// in and the one it leaves in (cos_theta = 1: straight on), per steradian.
inline double hg_phase(double cos_theta, double g) {
    const double d = 1.0 + g * g - 2.0 * g * cos_theta;
    return (1.0 - g * g) / (4.0 * M_PI * d * std::sqrt(std::max(d, 1e-300)));
}

// The cosine of a scattering angle drawn exactly from hg_phase (inverting its CDF).
inline double hg_sample_cos(double g, double u) {
    if (std::fabs(g) < 1e-4) return 1.0 - 2.0 * u;
    const double s = (1.0 - g * g) / (1.0 - g + 2.0 * g * u);
    return std::clamp((1.0 + g * g - s * s) / (2.0 * g), -1.0, 1.0);
}

// A direction scattered from travel direction d (unit), drawn from hg_phase: its density
// in solid angle is hg_phase(dot(d, result), g), so f / pdf is 1.
inline Vec3 hg_sample(const Vec3& d, double g, double u1, double u2) {
    const double c = hg_sample_cos(g, u1), s = std::sqrt(std::max(0.0, 1.0 - c * c));
    const double phi = 2.0 * M_PI * u2;
    Vec3 t1, t2;
    orthonormal_basis(d, t1, t2);
    return normalize(t1 * (s * std::cos(phi)) + t2 * (s * std::sin(phi)) + d * c);
}

inline double channel(const Vec3& v, int c) { return c == 0 ? v.x : c == 1 ? v.y : v.z; }

// Free-flight sampling along a ray through a homogeneous medium up to the next surface at
// distance tmax (inf: none). The channel whose extinction draws the distance is chosen in
// proportion to the path throughput `tp` (uniformly where it is all zero), and the
// estimate is weighted by the balance heuristic over the three channels (the one-sample
// MIS of Mitsuba's and pbrt-v4's spectral media): the density of the distance is the
// channels' densities mixed by their probabilities. u in [0, 1) picks the channel and,
// rescaled, the distance.
// True: the ray scatters at distance t, and `weight` is Tr(t) sigma_s / pdf(t). False: it
// reaches tmax, and `weight` is Tr(tmax) / P(t >= tmax). tp times weight is then the
// throughput at the scattering point or at the surface.
inline bool sample_free_flight(const Medium& m, const Vec3& tp, double tmax, double u, double& t, Vec3& weight) {
    const Vec3 st = m.sigma_t();
    double p[3] = {std::max(0.0, tp.x), std::max(0.0, tp.y), std::max(0.0, tp.z)};
    double sum = p[0] + p[1] + p[2];
    if (!(sum > 0) || !std::isfinite(sum)) p[0] = p[1] = p[2] = sum = 1.0;
    for (double& q : p) q /= sum;
    int c = 0;
    double lo = 0;
    for (; c < 2; ++c) {
        if (u < lo + p[c]) break;
        lo += p[c];
    }
    while (p[c] <= 0 && c > 0) lo -= p[--c];  // u fell past the last channel with weight
    const double v = std::clamp((u - lo) / p[c], 0.0, 1.0 - 1e-12);
    const double s = channel(st, c);
    t = s > 0 ? -std::log1p(-v) / s : INFINITY;
    if (t < tmax) {
        const Vec3 tr = transmittance(st, t);
        const double pdf = p[0] * st.x * tr.x + p[1] * st.y * tr.y + p[2] * st.z * tr.z;
        weight = pdf > 0 ? tr * m.sigma_s / pdf : Vec3{0, 0, 0};
        return true;
    }
    t = tmax;
    const Vec3 tr = transmittance(st, tmax);
    const double prob = p[0] * tr.x + p[1] * tr.y + p[2] * tr.z;
    weight = prob > 0 ? tr / prob : Vec3{0, 0, 0};
    return false;
}

}  // namespace rt
