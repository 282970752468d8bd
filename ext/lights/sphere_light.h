// Spherical point lights (gr.light's 4th argument {radius=, samples=}): soft shadows by
// sampling the sphere by solid angle. From a point p at distance d > r from the centre the
// sphere fills a cone of half-angle asin(r/d); directions are drawn uniformly in that cone
// (uniform in solid angle: cos(theta) uniform in [cos_max, 1]) and each is a shadow ray to
// the sphere's near surface. Each unblocked one adds 1/samples of the point light's Phong
// term with that direction, attenuated by the distance to the centre, so the light's power is
// the point light's, spread over a shadow penumbra. From inside the sphere it acts as a
// point light at its centre.
#pragma once
#include <cmath>

#include "math.h"

namespace rt {

struct ConeSample {
    Vec3 dir;     // unit, from p towards the sphere
    double dist;  // from p to the sphere's surface along dir
};

// u1, u2 in [0, 1): two dimensions of the sampler. `to_centre` = centre - p, length d > r.
inline ConeSample sample_sphere_cone(const Vec3& to_centre, double d, double r, double u1, double u2) {
    Vec3 w = to_centre / d;
    Vec3 t1, t2;
    orthonormal_basis(w, t1, t2);
    double sin_max2 = (r * r) / (d * d);
    double cos_max = std::sqrt(std::max(0.0, 1.0 - sin_max2));
    double cos_t = 1.0 - u1 * (1.0 - cos_max);
    double sin_t = std::sqrt(std::max(0.0, 1.0 - cos_t * cos_t));
    double phi = 2.0 * M_PI * u2;
    Vec3 dir = normalize(t1 * (sin_t * std::cos(phi)) + t2 * (sin_t * std::sin(phi)) + w * cos_t);
    // Nearest intersection of p + s dir with the sphere: s = d cos - sqrt(r^2 - d^2 sin^2).
    double disc = std::max(0.0, r * r - d * d * sin_t * sin_t);
    return {dir, d * cos_t - std::sqrt(disc)};
}

}  // namespace rt
