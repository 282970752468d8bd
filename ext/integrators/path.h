// Unidirectional path tracing (integrator='path', gr-api.md section 3): an unbiased
// estimate of the rendering equation with materials read physically (shading/bsdf.h),
// next-event estimation toward one light per vertex (lights/light_sampler.h), multiple
// importance sampling (power heuristic) between light and BSDF sampling, and Russian
// roulette once a path is rr_depth segments long. The photon-mapping integrator is the
// same loop with a caustic map (PathSettings::caustics).
#pragma once
#include <cstdint>
#include <memory>
#include <vector>

#include "cameras/camera.h"
#include "integrators/common.h"
#include "integrators/photon.h"
#include "lights/area_light.h"
#include "lights/background.h"
#include "sampling/sampler.h"
#include "scene.h"

namespace rt {

struct PathSettings {
    Background background;
    // The longest path, in segments from the camera (Mitsuba's max_depth): 1 shows only
    // what emits, 2 adds direct light, 3 one bounce of indirect light, and so on.
    int max_depth = 16;
    // Russian roulette from paths of this many segments on (Mitsuba starts at 5; from 3 a
    // Cornell box traces a fifth fewer rays a sample for about 8% more RMSE: unbiased either way).
    int rr_depth = 3;
    int threads = 0;  // 0: every core
    bool texture_filtering = true;
    SamplerKind sampler = SamplerKind::Sobol;
    uint32_t seed = 0;
    std::shared_ptr<const std::vector<AreaLight>> area_lights;  // emissive primitives, or null
    // Set: the photon-mapping integrator (integrators/photon.h). At surfaces with a
    // continuous lobe the path takes direct light (no MIS: it never continues by such a
    // lobe) and the caustic estimate from the photon_k nearest photons within the map's
    // radius, and it continues through mirrors and smooth glass only.
    std::shared_ptr<const CausticMap> caustics;
    int photon_k = 50;
};

// Sampler dimensions (sampling/dimensions.h): each path vertex takes the next eight from
// its sample's cursor, in this order: light u1, u2, light pick, roulette, then BSDF (or
// phase function) u1, u2, lobe pick and the free-flight distance of the ray that ends at
// the vertex, in a medium (two groups of four: the Sobol sampler stratifies each
// jointly), so vertex k (0: the camera ray's hit) reads kCameraDims + 8 k onwards.
// With the Sobol sampler only the first vertex draws Sobol values (a chunk's at once,
// sobol_group_block); the later ones draw independent hashed values of the same
// (seed, pixel, sample, dimension): by then a path's contribution is small and spread
// over many directions, stratifying it gains little (the Cornell box's RMSE at 16 spp was
// the same), and a scrambled Sobol value costs several times a hash. At the first
// vertex it pays: without it the Cornell box's RMSE at 16 spp is 8% higher.
constexpr uint32_t kPathDimsPerVertex = 8;

// One sample per film position, as render_whitted (integrators/whitted.h); the loop is the
// driver's (integrators/driver.h), path.cpp the kernel it calls at each hit.
RayCounts render_path(const Scene& scene, const Camera& camera, const SampleBatch& samples,
                      const PathSettings& settings, const SampleOutputs& out);

}  // namespace rt
