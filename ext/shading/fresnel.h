// The smooth dielectric interface: Snell's law and the exact Fresnel reflectance for
// unpolarised light (the mean of the s and p power coefficients; not Schlick's
// approximation, whose error at grazing angles on glass reaches a few per cent).
#pragma once
#include "math.h"

namespace rt {

// Fraction of light reflected at an interface from index eta_i (incident side) to eta_t,
// cos_i the cosine between the incident direction reversed and the normal (0..1).
// Beyond the critical angle everything is reflected (total internal reflection): 1.
inline double fresnel_dielectric(double cos_i, double eta_i, double eta_t) {
    cos_i = std::clamp(cos_i, 0.0, 1.0);
    double sin_t = eta_i / eta_t * std::sqrt(std::max(0.0, 1.0 - cos_i * cos_i));
    if (sin_t >= 1.0) return 1.0;
    double cos_t = std::sqrt(std::max(0.0, 1.0 - sin_t * sin_t));
    double rs = (eta_i * cos_i - eta_t * cos_t) / (eta_i * cos_i + eta_t * cos_t);
    double rp = (eta_t * cos_i - eta_i * cos_t) / (eta_t * cos_i + eta_i * cos_t);
    return 0.5 * (rs * rs + rp * rp);
}

// Refracted direction of unit d through a surface with unit normal n facing the incoming
// ray (dot(d, n) < 0), eta = eta_i / eta_t. False on total internal reflection.
inline bool refract(const Vec3& d, const Vec3& n, double eta, Vec3& out) {
    double cos_i = -dot(d, n);
    double k = 1.0 - eta * eta * (1.0 - cos_i * cos_i);
    if (k < 0) return false;
    out = normalize(d * eta + n * (eta * cos_i - std::sqrt(k)));
    return true;
}

}  // namespace rt
