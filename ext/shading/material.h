// Surface and light descriptions as the gr API gives them (linear RGB).
#pragma once
#include "math.h"

namespace rt {

struct Material {
    // Defaults match gr.material{} (raytracer/scene/materials.py); Python always sends all fields.
    Vec3 kd{0.5, 0.5, 0.5};  // diffuse
    Vec3 ks{0, 0, 0};        // specular
    double shininess = 1;    // Phong exponent
    Vec3 reflect{0, 0, 0};   // mirror reflectivity (gr.material's 4th argument)
    static constexpr int kFields = 10;  // kd(3) ks(3) shininess reflect(3): the row layout from Python
};

// Point light with the classic falloff I / (c0 + c1 d + c2 d^2).
struct PointLight {
    Vec3 position, colour;
    double c0 = 1, c1 = 0, c2 = 0;
    double radius = 0;   // > 0: a spherical light with soft shadows (lights/sphere_light.h)
    int samples = 1;     // shadow rays per lit point for a spherical light
    static constexpr int kFields = 9;  // position(3) colour(3) falloff(3) [+ radius, samples]
    double attenuation(double d) const { return 1.0 / (c0 + c1 * d + c2 * d * d); }
};

}  // namespace rt
