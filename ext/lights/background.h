// What a ray that leaves the scene sees: a colour, a vertical gradient about the camera's up
// (the classic look), or a latitude-longitude environment image (lights/environment.h).
// Under the path tracer it is also a light at infinity, sampled for direct light.
#pragma once
#include <cmath>

#include "lights/environment.h"
#include "lights/environment_sampling.h"
#include "math.h"

namespace rt {

struct Background {
    Vec3 top{0, 0, 0}, bottom{0, 0, 0};
    Vec3 up{0, 1, 0};
    Environment environment;  // replaces the gradient when present
    // The environment's importance sampling (built once a render), or null: then
    // directions are drawn uniformly over the sphere.
    const EnvironmentSampler* sampler = nullptr;

    Vec3 radiance(const Vec3& d) const {
        if (environment.present()) return environment.lookup(d);
        double t = 0.5 * (dot(d, up) + 1.0);
        return bottom * (1.0 - t) + top * t;
    }
    bool black() const {
        if (environment.present()) return sampler && sampler->mean_luminance() <= 0;
        return max_component(top) <= 0 && max_component(bottom) <= 0;
    }

    // A direction to sample it by, and its solid-angle density: by the environment image's
    // brightness, or uniform over the sphere for a colour or gradient.
    Vec3 sample(double u1, double u2, double& pdf) const {
        if (importance()) return sampler->sample(u1, u2, pdf);
        double z = 1.0 - 2.0 * u1, r = std::sqrt(std::max(0.0, 1.0 - z * z)), phi = 2.0 * M_PI * u2;
        pdf = 1.0 / (4.0 * M_PI);
        return {r * std::cos(phi), r * std::sin(phi), z};
    }
    double pdf(const Vec3& d) const { return importance() ? sampler->pdf(d) : 1.0 / (4.0 * M_PI); }

  private:
    bool importance() const { return environment.present() && sampler && !sampler->empty(); }
};

}  // namespace rt
