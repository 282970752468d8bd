// Recursive (Whitted) ray tracing with the classic gr lighting: ambient, Phong point
// lights with falloff and hard shadows, mirror reflection and Fresnel-weighted refraction
// (nested media, Beer-Lambert absorption) up to max_depth bounces; textures modulate kd,
// bump and normal maps tilt the shading normal.
#pragma once
#include <cstdint>
#include <memory>
#include <vector>

#include "cameras/camera.h"
#include "integrators/common.h"
#include "lights/area_light.h"
#include "lights/environment.h"
#include "sampling/sampler.h"
#include "scene.h"

namespace rt {

struct WhittedSettings {
    Vec3 ambient{0, 0, 0};
    Vec3 background_top{0, 0, 0}, background_bottom{0, 0, 0};  // vertical gradient over view directions
    int max_depth = 5;                                         // mirror / refraction bounces after the primary hit
    double min_throughput = 1e-3;              // a reflected or refracted ray weighing less than this is not traced
    int threads = 0;                           // 0: every core
    bool texture_filtering = true;             // false: textures point-sampled (tests' and benchmarks' baseline)
    Environment environment;                   // replaces the gradient when present
    SamplerKind sampler = SamplerKind::Sobol;  // dimensions past the camera's: sampling/dimensions.h
    uint32_t seed = 0;
    int toon_bands = 0;  // > 0: cel shading, Phong's terms quantised (shading/phong.h toon)
    // Emissive primitives sampled for direct light (lights/area_light.h); built once a
    // render and shared by its batches, or null for none.
    std::shared_ptr<const std::vector<AreaLight>> area_lights;
};

// Traces each sample of the batch through the wavefront driver (integrators/driver.h;
// whitted.cpp is the kernel it calls at each hit) and writes its linear RGB radiance, AOVs
// and film position to `out` (integrators/common.h; a null output costs nothing). Samples
// are independent, so the result is the same at any thread count.
RayCounts render_whitted(const Scene& scene, const Camera& camera, const SampleBatch& samples,
                         const WhittedSettings& settings, const SampleOutputs& out);

// Background radiance seen along unit direction d.
Vec3 background(const WhittedSettings& s, const Camera& c, const Vec3& d);

}  // namespace rt
