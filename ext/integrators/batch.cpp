#include "integrators/batch.h"

#include <stdexcept>

namespace rt {

RayCounts trace_samples(const Scene& scene, const Camera& camera, const IntegratorSettings& settings,
                        const SampleBatch& samples, const SampleOutputs& out,
                        std::vector<std::vector<FilmSplat>>* splats) {
    if (const auto* w = std::get_if<WhittedSettings>(&settings)) return render_whitted(scene, camera, samples, *w, out);
    if (const auto* r = std::get_if<RadiositySettings>(&settings))
        return render_radiosity(scene, camera, samples, *r, out);
    if (std::holds_alternative<MltSettings>(settings))
        throw std::invalid_argument("integrator 'mlt' renders the whole image at once (MltRender), not batches");
    if (const auto* b = std::get_if<BdptSettings>(&settings))
        return render_bdpt(scene, camera, samples, *b, out, splats);
    return render_path(scene, camera, samples, std::get<PathSettings>(settings), out);
}

RayCounts render_batch(const Scene& scene, const Camera& camera, const IntegratorSettings& settings,
                       const CameraSampling& sampling, const uint32_t* pixels, size_t pixel_count, uint32_t first,
                       uint32_t per_pixel, Film& film, Recorder* recorder) {
    CameraSampleRequest req = sampling.request;
    req.pixels = pixels;
    req.pixel_count = pixel_count;
    req.first = first;
    req.per_pixel = per_pixel;
    SampleBatch batch;
    batch.generate = &req;
    batch.count = pixel_count * per_pixel;
    batch.shutter_open = sampling.shutter_open;
    batch.shutter_close = sampling.shutter_close;
    const size_t n = batch.count;
    const bool aovs = !film.aov.empty();
    if (film.batch_film.size() < 2 * n) film.batch_film.resize(2 * n);
    if (film.batch_radiance.size() < 3 * n) film.batch_radiance.resize(3 * n);
    if (aovs && film.batch_aov.size() < kAovFloats * n) film.batch_aov.resize(kAovFloats * n);
    SampleOutputs out{film.batch_radiance.data(), aovs ? film.batch_aov.data() : nullptr, film.batch_film.data(),
                      recorder};
    const bool bdpt = std::holds_alternative<BdptSettings>(settings);
    RayCounts counts = trace_samples(scene, camera, settings, batch, out, bdpt ? &film.batch_splats : nullptr);
    const int threads = std::visit([](const auto& s) { return s.threads; }, settings);
    film.add(out.film, 2, out.radiance, out.aov, n, threads);
    if (bdpt) film.add_splats(film.batch_splats, (double)n);  // one light subpath a sample
    return counts;
}

}  // namespace rt
