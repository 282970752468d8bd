// Recursive (Whitted) ray tracing with the classic gr lighting: ambient, Phong point
// lights with falloff and hard shadows, mirror reflection and Fresnel-weighted refraction
// (nested media, Beer-Lambert absorption) up to max_depth bounces; textures modulate kd,
// bump and normal maps tilt the shading normal.
#pragma once
#include <cstdint>

#include "camera.h"
#include "scene.h"

namespace rt {

struct WhittedSettings {
    Vec3 ambient{0, 0, 0};
    Vec3 background_top{0, 0, 0}, background_bottom{0, 0, 0};  // vertical gradient over view directions
    int max_depth = 5;               // mirror / refraction bounces after the primary hit
    double min_throughput = 1e-3;    // a reflected or refracted ray weighing less than this is not traced
    int threads = 0;                 // 0: every core
    bool texture_filtering = true;   // false: textures point-sampled (tests' and benchmarks' baseline)
};

struct RayCounts {
    uint64_t primary = 0, shadow = 0, secondary = 0;
    uint64_t total() const { return primary + shadow + secondary; }
};

// Traces one sample per film position (x, y pairs, pixels) and writes linear RGB radiance,
// 3 floats a sample. Samples are independent, so the result is the same at any thread count.
RayCounts render_whitted(const Scene& scene, const Camera& camera, const float* film_xy, size_t count,
                         const WhittedSettings& settings, float* radiance_out);

// Background radiance seen along unit direction d.
Vec3 background(const WhittedSettings& s, const Camera& c, const Vec3& d);

}  // namespace rt
