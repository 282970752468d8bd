// The GGX (Trowbridge-Reitz) microfacet distribution and its Smith shadowing term, for the
// path tracer's rough conductor and rough dielectric (shading/bsdf.h). The path tracer
// draws facet normals from the distribution of normals visible from wo (Heitz 2018,
// "Sampling the GGX Distribution of Visible Normals"): density G1(wo, m) (wo.m) D(m) / (wo.n),
// which never draws a facet wo cannot see and keeps the weight f cos / pdf near the albedo
// at grazing angles, where drawing from D(m) cos(theta_m) (shading/glossy.h's
// sample_ggx_normal, which the Whitted integrator's glossy rays use) gives rare large weights.
#pragma once
#include <cmath>

#include "math.h"

namespace rt {

// D(m) for cos_m = n.m: alpha^2 / (pi ((n.m)^2 (alpha^2 - 1) + 1)^2); 0 below the surface.
inline double ggx_d(double cos_m, double alpha) {
    if (cos_m <= 0) return 0;
    double a2 = alpha * alpha, t = cos_m * cos_m * (a2 - 1.0) + 1.0;
    return a2 / (M_PI * t * t);
}

// Smith's masking of direction v by microfacets of normal m on a surface of normal n:
// 2 / (1 + sqrt(1 + alpha^2 tan^2 theta_v)), zero where v sees m's back.
inline double ggx_g1(const Vec3& v, const Vec3& m, const Vec3& n, double alpha) {
    double vn = dot(v, n);
    if (dot(v, m) * vn <= 0) return 0;
    double c2 = vn * vn, t2 = std::max(0.0, 1.0 - c2) / c2;
    return 2.0 / (1.0 + std::sqrt(1.0 + alpha * alpha * t2));
}

// A GGX facet normal visible from wo (unit, above the surface of unit normal n), for
// sampler values u1, u2 in [0, 1): Heitz's construction in the frame (t1, t2, n), where
// stretching by alpha turns the distribution into that of a hemisphere of unit radius.
inline Vec3 sample_ggx_visible_normal(const Vec3& n, const Vec3& wo, double alpha, double u1, double u2) {
    Vec3 b1, b2;
    orthonormal_basis(n, b1, b2);
    // wo in the local frame, stretched.
    Vec3 v = normalize(Vec3(alpha * dot(wo, b1), alpha * dot(wo, b2), dot(wo, n)));
    double len2 = v.x * v.x + v.y * v.y;
    Vec3 T1 = len2 > 0 ? Vec3(-v.y, v.x, 0) / std::sqrt(len2) : Vec3(1, 0, 0);
    Vec3 T2 = cross(v, T1);
    // A point on the disc, squashed onto the part of it the projected hemisphere covers.
    double r = std::sqrt(u1), phi = 2.0 * M_PI * u2;
    double p1 = r * std::cos(phi), p2 = r * std::sin(phi);
    double h = 0.5 * (1.0 + v.z);
    p2 = (1.0 - h) * std::sqrt(std::max(0.0, 1.0 - p1 * p1)) + h * p2;
    Vec3 nh = T1 * p1 + T2 * p2 + v * std::sqrt(std::max(0.0, 1.0 - p1 * p1 - p2 * p2));
    // Unstretched, back in the world.
    Vec3 m_local = normalize(Vec3(alpha * nh.x, alpha * nh.y, std::max(1e-9, nh.z)));
    return normalize(b1 * m_local.x + b2 * m_local.y + n * m_local.z);
}

}  // namespace rt
