// Bidirectional path tracing (integrator='bdpt', gr-api.md section 4; Veach 1997 ch. 10,
// pbrt-v4's BDPTIntegrator): each camera sample traces a camera subpath and a light
// subpath, side by side in the driver's streams (integrators/driver.h), and joins them by
// every strategy (s light vertices, t camera vertices):
//   s = 0        the camera subpath hits an emitter
//   s = 1        a light sample at a camera vertex (next-event estimation, lights/light_sampler.h)
//   s, t >= 2    a shadow ray between a light vertex and a camera vertex
//   t = 1        a light vertex seen by the camera (light tracing), splatted to the film
//                at the pixel it projects to (pinhole cameras)
// each weighted by multiple importance sampling (the power heuristic over every strategy
// that could have made the path, integrators/bdpt_mis.h). Materials are the path tracer's
// (shading/bsdf.h), lights its light sampler's. The background is an emitter only for the
// camera subpath (s = 0 and s = 1, weighted against each other as in the path tracer):
// light subpaths start at point lights and area lights.
#pragma once
#include <cstdint>
#include <memory>
#include <vector>

#include "cameras/camera.h"
#include "film/film.h"
#include "integrators/common.h"
#include "lights/area_light.h"
#include "lights/background.h"
#include "sampling/sampler.h"
#include "scene.h"

namespace rt {

struct BdptSettings {
    Background background;
    int max_depth = 16;  // the longest path, in segments (the path tracer's meaning)
    int rr_depth = 3;    // Russian roulette on each subpath from this many segments on
    int threads = 0;
    bool texture_filtering = true;
    SamplerKind sampler = SamplerKind::Sobol;
    uint32_t seed = 0;
    std::shared_ptr<const std::vector<AreaLight>> area_lights;
    // The render option bdpt={s=, t=, weighted=} (a debugging aid): only strategy (s, t)
    // adds to the image, with weight 1 (weighted: its MIS weight); s < 0: every strategy.
    int strategy_s = -1, strategy_t = -1;
    bool strategy_weighted = false;
    // MLT with a separate pass for the emitters and background seen directly (the render
    // option mlt={direct=N}, raytracer/driver.py): the paths of one segment add nothing here.
    bool skip_direct = false;
    // What strategy (s, t) adds, given its MIS weight w.
    double strategy_weight(int s, int t, double w) const {
        if (skip_direct && s + t == 2) return 0.0;
        if (strategy_s < 0) return w;
        return s == strategy_s && t == strategy_t ? (strategy_weighted ? w : 1.0) : 0.0;
    }
};

// One camera sample per film position, as render_path; the light-tracing splats of chunk
// c go to (*splats)[c] in a fixed order (null: dropped), so that merged chunk by chunk
// they are the same at any thread count.
RayCounts render_bdpt(const Scene& scene, const Camera& camera, const SampleBatch& samples,
                      const BdptSettings& settings, const SampleOutputs& out,
                      std::vector<std::vector<FilmSplat>>* splats);

}  // namespace rt
