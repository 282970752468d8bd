// The GGX (Trowbridge-Reitz) microfacet distribution and its Smith shadowing term, for the
// path tracer's rough conductor and rough dielectric (shading/bsdf.h). Normals are drawn
// by sample_ggx_normal (shading/glossy.h) with density D(m) cos(theta_m), the same lobe
// the Whitted integrator's glossy rays use, so both integrators blur a material alike.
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

// Density of sample_ggx_normal drawing m: D(m) cos(theta_m).
inline double ggx_normal_pdf(const Vec3& m, const Vec3& n, double alpha) {
    double c = dot(m, n);
    return ggx_d(c, alpha) * c;
}

}  // namespace rt
