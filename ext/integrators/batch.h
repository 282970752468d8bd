// One batch of samples end to end, the way a render goes: the core makes the samples'
// values (which pixels and which sample indices the caller chose), the camera rays, traces
// and shades them with the integrator the settings name, and splats them into the film it
// holds (film/film.h). Python decides only which samples to take (raytracer/driver.py).
#pragma once
#include <variant>

#include "cameras/camera.h"
#include "film/film.h"
#include "integrators/bdpt.h"
#include "integrators/mlt.h"
#include "integrators/path.h"
#include "integrators/radiosity.h"
#include "integrators/whitted.h"
#include "sampling/camera_samples.h"
#include "scene.h"

namespace rt {

// The integrator and its settings: 'whitted', 'path' (which with a caustic map is 'photon'), 'bdpt',
// 'mlt' (which renders the whole image at once, MltRender: not by batches), 'radiosity'.
using IntegratorSettings = std::variant<WhittedSettings, PathSettings, BdptSettings, MltSettings, RadiositySettings>;

// Traces a batch with the integrator of `settings` (render_whitted, render_path or
// render_bdpt, whose light-tracing splats go to `splats` if given).
RayCounts trace_samples(const Scene& scene, const Camera& camera, const IntegratorSettings& settings,
                        const SampleBatch& samples, const SampleOutputs& out,
                        std::vector<std::vector<FilmSplat>>* splats = nullptr);

// How a render's camera samples are made, but for which ones: the sampler, seed, image
// width, spp (the stratified sampler's strata) and camera dimensions of CameraSampleRequest,
// and the shutter the time dimension is mapped onto.
struct CameraSampling {
    CameraSampleRequest request;  // pixels, first and per_pixel are the batch's
    double shutter_open = 0, shutter_close = 0;
};

// Samples first .. first + per_pixel - 1 of each of `pixel_count` pixels (pixel-major),
// traced and splatted into `film`. The film's sums do not depend on the thread count.
// recorder: records the ray tree (integrators/recorder.h; the settings must ask for one thread).
RayCounts render_batch(const Scene& scene, const Camera& camera, const IntegratorSettings& settings,
                       const CameraSampling& sampling, const uint32_t* pixels, size_t pixel_count, uint32_t first,
                       uint32_t per_pixel, Film& film, Recorder* recorder = nullptr);

}  // namespace rt
