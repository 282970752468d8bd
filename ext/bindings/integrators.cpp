// The integrators: Whitted, path and photon (with its caustic map). _core.Integrator
// renders a batch end to end into a _core.Film (integrators/batch.h); the probes
// _core.testing.render_whitted and render_path trace samples the caller made.
#include "bindings/convert.h"

#include "integrators/batch.h"
#include "integrators/kinds.h"
#include "parallel.h"

namespace rt::bind {

namespace {

// The options both integrators read, into either's settings (the fields have the same
// names): the depth limit, threads, texture filtering, sampler and seed, the area lights.
template <class Settings>
void read_trace_options(py::dict options, const Scene& scene, Settings& st) {
    st.max_depth = options["max_depth"].cast<int>();
    st.threads = options["threads"].cast<int>();
    if (options.contains("texture_filtering")) st.texture_filtering = options["texture_filtering"].cast<bool>();
    if (options.contains("seed")) st.seed = options["seed"].cast<uint32_t>();
    if (options.contains("sampler")) st.sampler = (SamplerKind)options["sampler"].cast<int>();
    auto area = scene.area_lights();  // found by the scene, once
    st.area_lights = area->empty() ? nullptr : area;
}

// The lat-long image of options["environment"], if any; `keep` holds the array while
// the core reads it.
Environment environment_of(py::dict options, Array<float>& keep) {
    if (!options.contains("environment") || options["environment"].is_none()) return {};
    keep = options["environment"].cast<Array<float>>();
    return environment_view(keep);
}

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

// What an integrator keeps alive while it renders: the environment image its settings
// view, its importance sampling, and the scene it traces.
struct Held {
    Array<float> environment;
    std::shared_ptr<EnvironmentSampler> environment_sampler;
};

WhittedSettings whitted_settings(py::dict options, const Scene& scene, Held& held) {
    WhittedSettings st;
    st.ambient = vec3(options["ambient"].cast<std::vector<double>>(), "ambient");
    st.background_top = vec3(options["background_top"].cast<std::vector<double>>(), "background_top");
    st.background_bottom = vec3(options["background_bottom"].cast<std::vector<double>>(), "background_bottom");
    read_trace_options(options, scene, st);
    st.environment = environment_of(options, held.environment);
    return st;
}

PathSettings path_settings(py::dict options, const Scene& scene, const Camera& cam, Held& held) {
    PathSettings st;
    st.background.top = vec3(options["background_top"].cast<std::vector<double>>(), "background_top");
    st.background.bottom = vec3(options["background_bottom"].cast<std::vector<double>>(), "background_bottom");
    st.background.up = cam.up;
    read_trace_options(options, scene, st);
    if (options.contains("rr_depth")) st.rr_depth = options["rr_depth"].cast<int>();
    st.background.environment = environment_of(options, held.environment);
    if (options.contains("environment_sampler") && !options["environment_sampler"].is_none()) {
        held.environment_sampler = options["environment_sampler"].cast<const EnvironmentSampling&>().sampler;
        st.background.sampler = held.environment_sampler.get();
    }
    if (options.contains("caustics") && !options["caustics"].is_none()) {
        st.caustics = options["caustics"].cast<const CausticPhotons&>().map;
        st.photon_k = options["photon_k"].cast<int>();
    }
    return st;
}

// A render's integrator with its settings, camera and scene, built once a render.
struct Integrator {
    py::object scene_handle;  // keeps the scene alive
    Scene* scene;
    Camera camera;
    Held held;
    IntegratorSettings settings;
};

}  // namespace

void bind_integrators(py::module_& m, py::module_& testing) {
    py::native_enum<IntegratorKind>(m, "IntegratorKind", "enum.IntEnum", "The integrators (integrators/kinds.h)")
        .value("whitted", IntegratorKind::Whitted)
        .value("path", IntegratorKind::Path)
        .value("photon", IntegratorKind::Photon)
        .finalize();
    py::native_enum<LensType>(m, "LensType", "enum.IntEnum", "The camera models (cameras/camera.h)")
        .value("pinhole", LensType::Pinhole)
        .value("thin", LensType::Thin)
        .value("ortho", LensType::Ortho)
        .value("fisheye", LensType::Fisheye)
        .value("panorama", LensType::Panorama)
        .finalize();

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
        .def(py::init([](py::object scene_obj, py::dict camera, py::dict options, IntegratorKind kind) {
                 Scene& scene = scene_obj.cast<Scene&>();
                 Integrator it{scene_obj, &scene, camera_from(camera), {}, WhittedSettings{}};
                 if (kind == IntegratorKind::Whitted)
                     it.settings = whitted_settings(options, scene, it.held);
                 else  // path, and photon: path with options['caustics'], the caustic map
                     it.settings = path_settings(options, scene, it.camera, it.held);
                 return it;
             }),
             py::arg("scene"), py::arg("camera"), py::arg("options"), py::arg("integrator"),
             "integrator: an IntegratorKind (photon: options['caustics'] holds its map); options as "
             "testing.render_whitted and render_path read them")
        .def(
            "render",
            [](Integrator& it, Film& film, const CameraSampling& sampler, const Array<uint32_t>& pixels, uint32_t first,
               uint32_t per_pixel) {
                if (per_pixel < 1) throw py::value_error("per_pixel must be >= 1");
                if (sampler.request.width != film.width) throw py::value_error("the sampler's width is not the film's");
                const size_t rows = (size_t)(film.y_end - film.y_begin);
                for (py::ssize_t i = 0; i < pixels.size(); ++i)
                    if (pixels.data()[i] / (uint32_t)film.width >= (uint32_t)film.y_begin + rows)
                        throw py::value_error("pixel " + std::to_string(pixels.data()[i]) + " below the film");
                RayCounts counts;
                {
                    py::gil_scoped_release nogil;
                    it.scene->commit();
                    counts = render_batch(*it.scene, it.camera, it.settings, sampler, pixels.data(),
                                          (size_t)pixels.size(), first, per_pixel, film);
                }
                return ray_counts(counts);
            },
            py::arg("film"), py::arg("sampler"), py::arg("pixels"), py::arg("first"), py::arg("per_pixel"),
            "Samples first .. first + per_pixel - 1 of each pixel (y * width + x): their values, camera rays, "
            "tracing, shading and the splat into `film`, in one call (GIL released); returns the ray counts");

    // Traces samples the caller made, with the settings an Integrator would hold.
    auto trace = [](Scene& scene, py::dict camera, const Array<float>& film, py::dict options, py::object out_obj,
                    py::object ids_obj, py::object aov_obj, const char* kind) {
        Camera cam = camera_from(camera);
        Held held;  // kept alive for the whole trace
        IntegratorSettings st = kind[0] == 'w' ? IntegratorSettings(whitted_settings(options, scene, held))
                                               : IntegratorSettings(path_settings(options, scene, cam, held));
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
        [trace](Scene& scene, py::dict camera, const Array<float>& film, py::dict options, py::object out,
                py::object ids, py::object aov) { return trace(scene, camera, film, options, out, ids, aov, "w"); },
        py::arg("scene"), py::arg("camera"), py::arg("film_xy"), py::arg("options"), py::arg("out") = py::none(),
        py::arg("ids") = py::none(), py::arg("aov") = py::none(),
        "Whitted-trace one sample per film row ((N,2) x, y or (N,5) x, y, lens u, v, time); returns "
        "(radiance float32 (N,3), ray counts). `out`, if given, receives the radiance and is returned; "
        "`ids` (N,2) uint32 pixel, sample index name each sample for the core's own dimensions; "
        "`aov`, a float32 (N,7) array, receives albedo, normal, distance of the primary hit.");
    testing.def(
        "render_path",
        [trace](Scene& scene, py::dict camera, const Array<float>& film, py::dict options, py::object out,
                py::object ids, py::object aov) { return trace(scene, camera, film, options, out, ids, aov, "p"); },
        py::arg("scene"), py::arg("camera"), py::arg("film_xy"), py::arg("options"), py::arg("out") = py::none(),
        py::arg("ids") = py::none(), py::arg("aov") = py::none(),
        "Path-trace one sample per film row (integrators/path.h); arguments and result as render_whitted. "
        "options: max_depth (longest path in segments), rr_depth, background, seed, sampler (the area lights are the "
        "scene's own).");

    m.def("default_threads", []() { return resolve_threads(0); });
}

}  // namespace rt::bind
