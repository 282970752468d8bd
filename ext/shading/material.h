// Surface and light descriptions as the gr API gives them (linear RGB).
#pragma once
#include "math.h"

namespace rt {

struct Material {
    // The defaults are gr.material{}'s: Python reads them, and every field's name, from
    // _core.Material (bindings/materials.cpp).
    Vec3 kd{0.5, 0.5, 0.5};    // diffuse (multiplied by the texture, if any)
    Vec3 ks{0, 0, 0};          // specular
    double shininess = 1;      // Phong exponent
    Vec3 reflect{0, 0, 0};     // mirror reflectivity (gr.material's 4th argument)
    Vec3 transmit{0, 0, 0};    // weight of the smooth dielectric interface (Fresnel-split)
    double ior = 1.5;          // index of refraction of the solid's inside
    Vec3 absorption{0, 0, 0};  // Beer-Lambert coefficient inside the solid, per scene unit
    int32_t texture = -1;      // index into Scene::textures modulating kd, or -1
    int32_t bump = -1;         // height map or normal map texture, or -1
    double bump_strength = 1;  // height map: bump height in scene units for texture value 1
    Vec3 emission{0, 0, 0};    // radiance leaving the front side (an area light, lights/area_light.h)
    double roughness = 0;      // > 0: glossy reflection and transmission (shading/glossy.h)
    int light_samples = 16;    // shadow rays per lit point to each emissive primitive of this material
    int glossy_samples = 16;   // glossy rays per hit at the first bounce (deeper bounces: 1)
    int32_t medium = -1;       // the participating medium inside the solid (Scene::media), or -1
    bool emissive() const { return max_component(emission) > 0; }
    bool transparent() const { return max_component(transmit) > 0; }
    // An index-matched boundary (transmit 1, ior 1, smooth, not emitting): light crosses it
    // unbent and undimmed, so it only says where a medium begins (gr-api.md section 4).
    bool null_boundary() const {
        return transmit.x == 1 && transmit.y == 1 && transmit.z == 1 && ior == 1 && roughness == 0 && !emissive();
    }
};

// Point light with the classic falloff I / (c0 + c1 d + c2 d^2), falloff = (c0, c1, c2)
// (_core.PointLight, bindings/lights.cpp).
struct PointLight {
    Vec3 position, colour;
    Vec3 falloff{1, 0, 0};
    double radius = 0;  // > 0: a spherical light with soft shadows (lights/sphere_light.h)
    int samples = 1;    // shadow rays per lit point for a spherical light
    double attenuation(double d) const { return 1.0 / (falloff.x + falloff.y * d + falloff.z * d * d); }
};

}  // namespace rt
