// The integrators: Whitted, path and photon (with its caustic map). _core.Integrator
// renders a batch end to end into a _core.Film (integrators/batch.h); the probes
// _core.testing.render_whitted and render_path trace samples the caller made.
#include "bindings/convert.h"

#include "integrators/batch.h"
#include "integrators/kinds.h"
#include "integrators/recorder.h"
#include "parallel.h"

namespace rt::bind {

namespace {

py::dict ray_counts(const RayCounts& counts) {
    py::dict c;
    c["primary"] = counts.primary;
    c["shadow"] = counts.shadow;
    c["secondary"] = counts.secondary;
    return c;
}

// What both integrators' bindings take besides the options: the samples, the ids that
// name them, and the buffers the radiance (and AOVs) go to.
struct RenderBuffers {
    SampleBatch batch;
    Array<uint32_t> ids;
    py::array_t<float> radiance;
    float* aov = nullptr;
    RenderBuffers(const Array<float>& film, py::object out_obj, py::object ids_obj, py::object aov_obj)
        : batch(sample_batch(film)) {
        if (!ids_obj.is_none()) {
            ids = ids_obj.cast<Array<uint32_t>>();
            if (ids.ndim() != 2 || ids.shape(1) != 2 || (size_t)ids.shape(0) != batch.count)
                throw py::value_error("ids must have shape (N, 2): pixel, sample index");
            batch.ids = ids.data();
        }
        // A caller rendering batch after batch passes the same output buffers again:
        // fresh ones would be page-faulted and zeroed by the kernel every time.
        radiance = output_array<float>(out_obj, batch.count, 3, "out");
        if (!aov_obj.is_none()) aov = output_array<float>(aov_obj, batch.count, kAovFloats, "aov").mutable_data();
    }
};

// A render's integrator with its settings, camera and scene, built once a render.
struct Integrator {
    py::object scene_handle;  // keeps the scene alive
    Scene* scene;
    Camera camera;
    Held held;
    IntegratorSettings settings;
    std::shared_ptr<MltRender> mlt;  // integrator 'mlt': its chains, made by the first render_mlt
};

}  // namespace

void bind_integrators(py::module_& m, py::module_& testing) {
    bind_enum<IntegratorKind>(m, "IntegratorKind", "The integrators (integrators/kinds.h)",
                              {{"whitted", IntegratorKind::Whitted},
                               {"path", IntegratorKind::Path},
                               {"photon", IntegratorKind::Photon},
                               {"bdpt", IntegratorKind::Bdpt},
                               {"mlt", IntegratorKind::Mlt},
                               {"radiosity", IntegratorKind::Radiosity}});
    bind_enum<LensType>(m, "LensType", "The camera models (cameras/camera.h)",
                        {{"pinhole", LensType::Pinhole},
                         {"thin", LensType::Thin},
                         {"ortho", LensType::Ortho},
                         {"fisheye", LensType::Fisheye},
                         {"panorama", LensType::Panorama}});

    py::class_<CausticPhotons>(m, "CausticPhotons",
                               "The caustic photon map of a render (integrators/photon.h), built once a render")
        .def(py::init([](Scene& scene, uint64_t photons, int max_depth, uint32_t seed, int threads) {
                 PhotonSettings ps;
                 ps.photons = photons;
                 ps.max_depth = max_depth;
                 ps.seed = seed;
                 ps.threads = threads;
                 py::gil_scoped_release nogil;
                 scene.commit();
                 auto lights = scene.area_lights();
                 return CausticPhotons{trace_caustic_photons(scene, *lights, ps)};
             }),
             py::arg("scene"), py::arg("photons"), py::arg("max_depth"), py::arg("seed") = 0, py::arg("threads") = 0)
        .def(
            "__len__", [](const CausticPhotons& c) { return c.map->map.size(); }, "photons stored")
        .def_property_readonly("emitted", [](const CausticPhotons& c) { return c.map->emitted; })
        .def_property_readonly(
            "radius", [](const CausticPhotons& c) { return c.map->radius; },
            "the farthest photon a caustic estimate takes")
        .def(
            "positions",
            [](const CausticPhotons& c) {
                const auto& ph = c.map->map.photons();
                py::array_t<double> out({(py::ssize_t)ph.size(), (py::ssize_t)7});
                auto o = out.mutable_unchecked<2>();
                for (size_t i = 0; i < ph.size(); ++i) {
                    o(i, 0) = ph[i].p.x, o(i, 1) = ph[i].p.y, o(i, 2) = ph[i].p.z;
                    o(i, 3) = ph[i].power.x, o(i, 4) = ph[i].power.y, o(i, 5) = ph[i].power.z;
                    o(i, 6) = dot(ph[i].wi, Vec3(0, 1, 0));
                }
                return out;
            },
            "(N, 7): position, power RGB, and the y of the arriving direction, of each stored photon (tests)");

    py::class_<Integrator>(m, "Integrator",
                           "A render's integrator, settings and camera (integrators/batch.h), built once a render")
        .def(py::init([](py::object scene_obj, py::dict camera, const BoundOptions& options, IntegratorKind kind) {
                 Scene& scene = scene_obj.cast<Scene&>();
                 Integrator it{scene_obj, &scene, camera_from(camera), {}, WhittedSettings{}};
                 it.settings = settings_of(kind, options, scene, it.camera, it.held);
                 return it;
             }),
             py::arg("scene"), py::arg("camera"), py::arg("options"), py::arg("integrator"),
             "integrator: an IntegratorKind (photon: options.caustics holds its map); options: an IntegratorOptions")
        .def(
            "render",
            [](Integrator& it, Film& film, const CameraSampling& sampler, const Array<uint32_t>& pixels, uint32_t first,
               uint32_t per_pixel, py::object recorder) {
                if (per_pixel < 1) throw py::value_error("per_pixel must be >= 1");
                if (sampler.request.width != film.width) throw py::value_error("the sampler's width is not the film's");
                const size_t rows = (size_t)(film.y_end - film.y_begin);
                for (py::ssize_t i = 0; i < pixels.size(); ++i)
                    if (pixels.data()[i] / (uint32_t)film.width >= (uint32_t)film.y_begin + rows)
                        throw py::value_error("pixel " + std::to_string(pixels.data()[i]) + " below the film");
                // A recording batch runs on one thread: the recorder's hooks see its rays in order.
                Recorder* rec = recorder.is_none() ? nullptr : recorder.cast<Recorder*>();
                IntegratorSettings one_thread;
                if (rec) {
                    one_thread = it.settings;
                    std::visit([](auto& s) { s.threads = 1; }, one_thread);
                }
                RayCounts counts;
                {
                    py::gil_scoped_release nogil;
                    it.scene->commit();
                    counts = render_batch(*it.scene, it.camera, rec ? one_thread : it.settings, sampler, pixels.data(),
                                          (size_t)pixels.size(), first, per_pixel, film, rec);
                }
                return ray_counts(counts);
            },
            py::arg("film"), py::arg("sampler"), py::arg("pixels"), py::arg("first"), py::arg("per_pixel"),
            py::arg("recorder") = py::none(),
            "Samples first .. first + per_pixel - 1 of each pixel (y * width + x): their values, camera rays, "
            "tracing, shading and the splat into `film`, in one call (GIL released); returns the ray counts. "
            "recorder: a Recorder that records the batch's ray tree (on one thread; rt explain)")
        .def(
            "render_mlt",
            [](Integrator& it, Film& film, int64_t steps) {
                const auto* st = std::get_if<MltSettings>(&it.settings);
                if (!st) throw py::value_error("render_mlt: the integrator is not 'mlt'");
                RayCounts counts;
                int64_t left;
                {
                    py::gil_scoped_release nogil;
                    it.scene->commit();
                    if (!it.mlt) it.mlt = std::make_shared<MltRender>(*it.scene, it.camera, *st);
                    left = it.mlt->run(film, steps, counts);
                }
                py::dict c = ray_counts(counts);
                c["steps_left"] = left;
                c["steps_total"] = it.mlt->steps_total();
                c["chains"] = it.mlt->chains();
                c["brightness"] = it.mlt->brightness();
                py::list means, squares;
                for (const auto& m : it.mlt->depth_means()) means.append(py::make_tuple(m[0], m[1], m[2]));
                for (const auto& m : it.mlt->depth_means(true)) squares.append(py::make_tuple(m[0], m[1], m[2]));
                c["depth_means"] = means;
                c["depth_squares"] = squares;
                c["depth_paths"] = py::cast(it.mlt->depth_paths());
                return c;
            },
            py::arg("film"), py::arg("steps"),
            "integrator 'mlt': `steps` more steps of every Markov chain (the first call runs the bootstrap) "
            "into `film`, which holds the whole image (GIL released); returns the ray counts and steps_left, "
            "steps_total, chains, brightness (the image's mean luminance: the bootstrap's BDPT samples and the large "
            "steps so far) "
            "and depth_means, depth_squares, depth_paths (each path depth's mean colour of its one-strategy paths so "
            "far, "
            "the mean of each channel's square, and the number of those paths)");

    // Traces samples the caller made, with the settings an Integrator would hold.
    auto trace = [](Scene& scene, py::dict camera, const Array<float>& film, const BoundOptions& options,
                    py::object out_obj, py::object ids_obj, py::object aov_obj, IntegratorKind kind) {
        Camera cam = camera_from(camera);
        Held held;  // kept alive for the whole trace
        IntegratorSettings st = settings_of(kind, options, scene, cam, held);
        RenderBuffers b(film, out_obj, ids_obj, aov_obj);
        RayCounts counts;
        {
            py::gil_scoped_release nogil;
            scene.commit();
            counts = trace_samples(scene, cam, st, b.batch, {b.radiance.mutable_data(), b.aov});
        }
        return py::make_tuple(b.radiance, ray_counts(counts));
    };
    testing.def(
        "render_whitted",
        [trace](Scene& scene, py::dict camera, const Array<float>& film, const BoundOptions& options, py::object out,
                py::object ids,
                py::object aov) { return trace(scene, camera, film, options, out, ids, aov, IntegratorKind::Whitted); },
        py::arg("scene"), py::arg("camera"), py::arg("film_xy"), py::arg("options"), py::arg("out") = py::none(),
        py::arg("ids") = py::none(), py::arg("aov") = py::none(),
        "Whitted-trace one sample per film row ((N,2) x, y or (N,5) x, y, lens u, v, time) with an "
        "IntegratorOptions; returns "
        "(radiance float32 (N,3), ray counts). `out`, if given, receives the radiance and is returned; "
        "`ids` (N,2) uint32 pixel, sample index name each sample for the core's own dimensions; "
        "`aov`, a float32 (N,7) array, receives albedo, normal, distance of the primary hit.");
    testing.def(
        "render_path",
        [trace](Scene& scene, py::dict camera, const Array<float>& film, const BoundOptions& options, py::object out,
                py::object ids,
                py::object aov) { return trace(scene, camera, film, options, out, ids, aov, IntegratorKind::Path); },
        py::arg("scene"), py::arg("camera"), py::arg("film_xy"), py::arg("options"), py::arg("out") = py::none(),
        py::arg("ids") = py::none(), py::arg("aov") = py::none(),
        "Path-trace one sample per film row (integrators/path.h); arguments and result as render_whitted. "
        "options: an IntegratorOptions (the area lights are the scene's own).");

    m.def("default_threads", []() { return resolve_threads(0); });
}

}  // namespace rt::bind
