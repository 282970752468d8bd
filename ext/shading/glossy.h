// Glossy reflection and transmission (gr.material{roughness = r}): the perfect mirror or
// refracted ray is replaced by rays through microfacet normals m drawn from the GGX
// (Trowbridge-Reitz) distribution around the shading normal, with alpha = roughness^2
// (Burley's remapping, which makes the blur grow evenly with roughness). m is drawn with
// density D(m) cos(theta_m), which in closed form is
//     tan^2(theta_m) = alpha^2 u1 / (1 - u1),   phi = 2 pi u2,
// i.e. P(theta_m <= t) = tan^2 t / (alpha^2 + tan^2 t). GGX rather than a Phong lobe:
// the path tracer reads roughness as a microfacet lobe (gr-api.md section 3), so both
// integrators blur the same material alike, and GGX's long tail gives the highlight halo
// of real rough metal. Each ray keeps the mirror's (or the interface's) weight divided
// by the ray count: the lobe moves light, it never adds or loses any, so a white glossy
// mirror in a uniform environment stays exactly uniform.
#pragma once
#include <cmath>

#include "math.h"
#include "shading/fresnel.h"

namespace rt {

// Most glossy rays a hit may spawn: a chunk's ray budget (integrators/whitted.cpp) holds
// 2 rays (glass) x 32 per sample.
constexpr int kMaxGlossySamples = 32;

inline double glossy_alpha(double roughness) { return roughness * roughness; }

// A GGX microfacet normal about unit n for sampler values u1, u2 in [0, 1).
inline Vec3 sample_ggx_normal(const Vec3& n, double alpha, double u1, double u2) {
    double t2 = alpha * alpha * u1 / std::max(1e-12, 1.0 - u1);
    double cos_t = 1.0 / std::sqrt(1.0 + t2), sin_t = std::sqrt(std::max(0.0, 1.0 - cos_t * cos_t));
    double phi = 2.0 * M_PI * u2;
    Vec3 t1, t2v;
    orthonormal_basis(n, t1, t2v);
    return normalize(t1 * (sin_t * std::cos(phi)) + t2v * (sin_t * std::sin(phi)) + n * cos_t);
}

// The glossy mirror direction of unit d off a surface with shading normal n (facing the
// ray) and geometric normal ng (same side). A microfacet that would send the ray below the
// surface is folded back: the reflection is mirrored about ng, so no weight is lost.
inline Vec3 glossy_reflect(const Vec3& d, const Vec3& n, const Vec3& ng, double alpha, double u1, double u2) {
    Vec3 m = sample_ggx_normal(n, alpha, u1, u2);
    if (dot(m, d) > 0) m = n;  // a facet seen from behind: keep the mean direction
    Vec3 r = normalize(d - m * (2.0 * dot(d, m)));
    if (dot(r, ng) <= 0) r = normalize(r - ng * (2.0 * dot(r, ng)));
    return r;
}

// The glossy refracted direction; `fallback` (the perfect refraction, already checked to
// go below the surface) is used when the microfacet refracts totally or above ng.
inline Vec3 glossy_refract(const Vec3& d, const Vec3& n, const Vec3& ng, double eta, double alpha, double u1, double u2,
                           const Vec3& fallback) {
    Vec3 m = sample_ggx_normal(n, alpha, u1, u2);
    Vec3 t;
    if (dot(m, d) < 0 && refract(d, m, eta, t) && dot(t, ng) < 0) return t;
    return fallback;
}

}  // namespace rt
