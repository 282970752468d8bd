// pybind11 bindings only: numpy arrays in, numpy arrays out, the GIL released around
// every long call (mesh parsing, BVH builds, rendering).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <chrono>

#include "cameras/camera.h"
#include "film/film.h"
#include "integrators/path.h"
#include "integrators/photon_map.h"
#include "integrators/whitted.h"
#include "lights/environment_sampling.h"
#include "lights/light_sampler.h"
#include "parallel.h"
#include "sampling/camera_samples.h"
#include "scene.h"
#include "shading/bsdf.h"
#include "shading/bump.h"
#include "shading/fresnel.h"
#include "shading/glossy.h"

namespace py = pybind11;
using namespace rt;

namespace {

template <class T>
using Array = py::array_t<T, py::array::c_style | py::array::forcecast>;

PyObject* g_obj_error = nullptr;

Vec3 vec3(const std::vector<double>& v, const char* what) {
    if (v.size() != 3) throw py::value_error(std::string(what) + " needs 3 components");
    return {v[0], v[1], v[2]};
}

// Rows of an (N, 3, 4) or (N, 4, 4) float64 array as affine maps.
std::vector<Affine> affines(const Array<double>& m) {
    if (m.ndim() != 3 || (m.shape(1) != 3 && m.shape(1) != 4) || m.shape(2) != 4)
        throw py::value_error("matrices must have shape (N, 3, 4) or (N, 4, 4)");
    std::vector<Affine> out((size_t)m.shape(0));
    auto r = m.unchecked<3>();
    for (py::ssize_t i = 0; i < m.shape(0); ++i) {
        for (int a = 0; a < 3; ++a)
            for (int b = 0; b < 4; ++b) out[i].m[a][b] = r(i, a, b);
        if (!(std::fabs(out[i].determinant()) > 0))
            throw py::value_error("matrix " + std::to_string(i) + " is singular (a scale of 0?)");
    }
    return out;
}

// Optional matrices at shutter close, one per matrix at open (None: nothing moves).
std::vector<Affine> end_affines(py::object m, size_t n) {
    if (m.is_none()) return {};
    auto out = affines(py::cast<Array<double>>(m));
    if (out.size() != n) throw py::value_error("end_matrices and matrices differ in length");
    return out;
}

// The emissive primitives Python found (raytracer/render.py area_light_rows): rows of
// kind, material, then the 3x4 world_from_object matrix row by row.
std::vector<AreaLight> area_lights_from(const Array<double>& rows) {
    if (rows.ndim() != 2 || rows.shape(1) != 14) throw py::value_error("area_lights must have shape (N, 14)");
    std::vector<AreaLight> out;
    auto r = rows.unchecked<2>();
    for (py::ssize_t i = 0; i < rows.shape(0); ++i) {
        int kind = (int)r(i, 0), material = (int)r(i, 1);
        if (kind != (int)AreaShape::Sphere && kind != (int)AreaShape::Disc && kind != (int)AreaShape::Rectangle)
            throw py::value_error("area light " + std::to_string(i) +
                                  ": only spheres, discs and rectangles are sampled");
        if (material < 0) throw py::value_error("area light " + std::to_string(i) + ": material index out of range");
        Affine m;
        for (int a = 0; a < 3; ++a)
            for (int b = 0; b < 4; ++b) m.m[a][b] = r(i, 2 + 4 * a + b);
        if (!(std::fabs(m.determinant()) > 0))
            throw py::value_error("area light " + std::to_string(i) + ": singular matrix");
        out.push_back(make_area_light((AreaShape)kind, material, m));
    }
    return out;
}

// Emissive mesh instances: (mesh, matrices (K, 3, 4), materials (K,)) tuples, each
// instance one light over all its triangles.
void add_mesh_lights(py::list groups, std::vector<AreaLight>& out) {
    for (py::handle g : groups) {
        auto t = g.cast<py::tuple>();
        auto mesh = t[0].cast<std::shared_ptr<MeshShape>>();
        auto xf = affines(t[1].cast<Array<double>>());
        auto mats = t[2].cast<Array<int32_t>>();
        if ((size_t)mats.size() != xf.size())
            throw py::value_error("area_meshes: matrices and materials differ in length");
        const Mesh& m = mesh->mesh();
        for (size_t i = 0; i < xf.size(); ++i) {
            int32_t material = mats.data()[i];
            if (material < 0) throw py::value_error("area_meshes: material index out of range");
            out.push_back(make_mesh_light(m.positions.data(), m.triangles.data(), m.triangle_count(), material, xf[i]));
        }
    }
}

// What render_whitted's options["area_lights"] holds: the lights built once (an AreaLights
// object from raytracer/render.py), or rows (and options["area_meshes"]) to build now.
struct AreaLightSet {
    std::shared_ptr<const std::vector<AreaLight>> lights;
};

// An environment image's importance sampling, built once a render (lights/environment_sampling.h).
struct EnvironmentSampling {
    Array<float> image;  // what the sampler was built from, kept alive with it
    std::shared_ptr<EnvironmentSampler> sampler = std::make_shared<EnvironmentSampler>();
};

// The caustic photon map of a render (integrators/photon.h), built once and shared by its batches.
struct CausticPhotons {
    std::shared_ptr<const CausticMap> map;
};

std::shared_ptr<const std::vector<AreaLight>> area_lights_of(py::dict options, const Scene& scene) {
    std::shared_ptr<const std::vector<AreaLight>> lights;
    if (options.contains("area_lights") && py::isinstance<AreaLightSet>(options["area_lights"])) {
        lights = options["area_lights"].cast<const AreaLightSet&>().lights;
    } else {
        auto built = std::make_shared<std::vector<AreaLight>>();
        if (options.contains("area_lights") && !options["area_lights"].is_none())
            *built = area_lights_from(options["area_lights"].cast<Array<double>>());
        if (options.contains("area_meshes") && !options["area_meshes"].is_none())
            add_mesh_lights(options["area_meshes"].cast<py::list>(), *built);
        lights = built;
    }
    for (const AreaLight& a : *lights)
        if ((size_t)a.material >= scene.materials.size())
            throw py::value_error("area light material " + std::to_string(a.material) + " out of range");
    return lights->empty() ? nullptr : lights;
}

// The options both integrators read, into either's settings (the fields have the same
// names): the depth limit, threads, texture filtering, sampler and seed, the area lights.
template <class Settings>
void read_trace_options(py::dict options, const Scene& scene, Settings& st) {
    st.max_depth = options["max_depth"].cast<int>();
    st.threads = options["threads"].cast<int>();
    if (options.contains("texture_filtering")) st.texture_filtering = options["texture_filtering"].cast<bool>();
    if (options.contains("seed")) st.seed = options["seed"].cast<uint32_t>();
    if (options.contains("sampler")) st.sampler = (SamplerKind)options["sampler"].cast<int>();
    st.area_lights = area_lights_of(options, scene);
}

// A view of an (H, W, 3) float32 lat-long image (the array must outlive it).
Environment environment_view(const Array<float>& env) {
    if (env.ndim() != 3 || env.shape(2) != 3 || env.shape(0) < 1 || env.shape(1) < 1)
        throw py::value_error("environment must have shape (H, W, 3)");
    return {env.data(), (int)env.shape(1), (int)env.shape(0)};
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

Camera camera_from(py::dict c) {
    Camera cam = Camera::look(vec3(c["eye"].cast<std::vector<double>>(), "eye"),
                              vec3(c["view"].cast<std::vector<double>>(), "view"),
                              vec3(c["up"].cast<std::vector<double>>(), "up"), c["fovy"].cast<double>(),
                              c["width"].cast<int>(), c["height"].cast<int>());
    // The lens fields (raytracer/scene/job.py); a dict without them is the classic pinhole.
    if (c.contains("lens")) {
        int t = c["lens"].cast<int>();
        if (t < 0 || t > 4) throw py::value_error("unknown lens type " + std::to_string(t));
        cam.type = (LensType)t;
    }
    if (c.contains("aperture")) cam.lens_radius = 0.5 * c["aperture"].cast<double>();
    if (c.contains("focal_distance")) cam.focal_distance = c["focal_distance"].cast<double>();
    if (c.contains("fov")) cam.half_fov = 0.5 * c["fov"].cast<double>() * M_PI / 180.0;
    return cam;
}

// (N, 2) film positions or (N, 5) film x, y, lens u, v, time.
SampleBatch sample_batch(const Array<float>& film) {
    if (film.ndim() != 2 || (film.shape(1) != 2 && film.shape(1) != 5))
        throw py::value_error("film samples must have shape (N, 2) or (N, 5)");
    SampleBatch b;
    b.film = film.data();
    b.stride = (int)film.shape(1);
    b.count = (size_t)film.shape(0);
    return b;
}

// A writable C-contiguous array of `dtype` with `count` rows of `cols`, or a fresh one.
template <class T>
py::array_t<T> output_array(py::object given, size_t count, int cols, const char* what) {
    if (given.is_none()) return Array<T>({(py::ssize_t)count, (py::ssize_t)cols});
    auto a = py::array_t<T>::ensure(given);
    if (!a || a.ndim() != 2 || a.shape(0) != (py::ssize_t)count || a.shape(1) != cols ||
        !(a.flags() & py::array::c_style) || !a.writeable())
        throw py::value_error(std::string(what) + " must be a writable C-contiguous array of shape (N, " +
                              std::to_string(cols) + ")");
    return a;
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

// A writable C-contiguous float64 array of exactly `size` values, or null for None.
double* double_buffer(py::object given, size_t size, const char* what) {
    if (given.is_none()) return nullptr;
    auto a = py::array_t<double>::ensure(given);
    if (!a || (size_t)a.size() != size || !(a.flags() & py::array::c_style) || !a.writeable())
        throw py::value_error(std::string(what) + ": a writable C-contiguous float64 array of " + std::to_string(size) +
                              " values expected");
    return a.mutable_data();
}

// A flat vector of 3-tuples as an (N, 3) array (a copy).
template <class T>
Array<T> rows_of_3(const std::vector<T>& v) {
    Array<T> a({(py::ssize_t)(v.size() / 3), (py::ssize_t)3});
    std::copy(v.begin(), v.begin() + 3 * (v.size() / 3), a.mutable_data());
    return a;
}

// Rays (directions normalised, unbounded, time 0) from the (N, 3) arrays of the query bindings.
std::vector<Ray> rays_from(const Array<double>& origins, const Array<double>& directions) {
    if (origins.ndim() != 2 || origins.shape(1) != 3 || directions.ndim() != 2 || directions.shape(1) != 3 ||
        origins.shape(0) != directions.shape(0))
        throw py::value_error("origins and directions must both have shape (N, 3)");
    size_t n = (size_t)origins.shape(0);
    std::vector<Ray> rays(n);
    for (size_t i = 0; i < n; ++i) {
        const double* o = origins.data() + 3 * i;
        const double* d = directions.data() + 3 * i;
        rays[i] = {{o[0], o[1], o[2]}, normalize(Vec3(d[0], d[1], d[2])), INFINITY};
    }
    return rays;
}

const float* film_pointer(const Array<float>& xy) {
    if (xy.ndim() != 2 || xy.shape(1) != 2) throw py::value_error("film samples must have shape (N, 2)");
    return xy.data();
}

// A texture from the dict raytracer/textures/ builds (Texture::as_core).
Texture texture_from(py::dict d) {
    Texture t;
    int kind = d["kind"].cast<int>();
    if (kind < 0 || kind > (int)TextureKind::Wood)
        throw py::value_error("unknown texture kind " + std::to_string(kind));
    t.kind = (TextureKind)kind;
    t.scale = vec3(d["scale"].cast<std::vector<double>>(), "scale");
    t.offset = vec3(d["offset"].cast<std::vector<double>>(), "offset");
    t.a = vec3(d["a"].cast<std::vector<double>>(), "a");
    t.b = vec3(d["b"].cast<std::vector<double>>(), "b");
    t.octaves = d["octaves"].cast<int>();
    t.frequency = d["frequency"].cast<double>();
    t.turbulence = d["turbulence"].cast<double>();
    t.normal_map = d["normal_map"].cast<bool>();
    t.world_space = d["world_space"].cast<bool>();
    for (py::handle lv : d["levels"].cast<py::list>()) {
        Array<float> a = lv.cast<Array<float>>();
        if (a.ndim() != 3 || a.shape(2) != 3 || a.shape(0) < 1 || a.shape(1) < 1)
            throw py::value_error("texture levels must have shape (H, W, 3)");
        MipLevel m;
        m.height = (int)a.shape(0);
        m.width = (int)a.shape(1);
        m.rgb.assign(a.data(), a.data() + a.size());
        t.levels.push_back(std::move(m));
    }
    if (t.kind == TextureKind::Image && t.levels.empty()) throw py::value_error("an image texture needs levels");
    return t;
}

Vec3 row3(const Array<double>& a, size_t i) {
    const double* p = a.data() + 3 * i;
    return {p[0], p[1], p[2]};
}

}  // namespace

PYBIND11_MODULE(_core, mod) {
    mod.doc() = "rt's compiled core: Embree scene, analytic shapes, meshes, integrators";

    g_obj_error = PyErr_NewException("raytracer._core.ObjError", PyExc_ValueError, nullptr);
    mod.attr("ObjError") = py::handle(g_obj_error);
    py::register_exception_translator([](std::exception_ptr p) {
        try {
            if (p) std::rethrow_exception(p);
        } catch (const ObjError& e) {
            py::tuple args = py::make_tuple(e.path, e.line, std::string(e.what()));
            PyErr_SetObject(g_obj_error, args.ptr());
        }
    });

    py::class_<MeshShape, std::shared_ptr<MeshShape>>(mod, "Mesh", "A triangle mesh with its own BVH")
        .def_static(
            "load",
            [](const std::string& path) {
                py::gil_scoped_release nogil;
                return std::make_shared<MeshShape>(load_obj(path));
            },
            py::arg("path"), "Parse a Wavefront OBJ file; raises ObjError(path, line, message)")
        .def_static(
            "parse",
            [](const std::string& text, const std::string& name) {
                return std::make_shared<MeshShape>(parse_obj(text, name));
            },
            py::arg("text"), py::arg("name") = "<text>", "Parse OBJ text held in memory")
        .def_property_readonly("path", [](const MeshShape& m) { return m.mesh().path; })
        .def_property_readonly("vertex_count", [](const MeshShape& m) { return m.mesh().vertex_count(); })
        .def_property_readonly("triangle_count", [](const MeshShape& m) { return m.mesh().triangle_count(); })
        .def_property_readonly("has_normals", [](const MeshShape& m) { return m.mesh().has_normals(); })
        .def_property_readonly("bounds",
                               [](const MeshShape& m) {
                                   const Bounds3& b = m.mesh().bounds;
                                   return py::make_tuple(py::make_tuple(b.lo.x, b.lo.y, b.lo.z),
                                                         py::make_tuple(b.hi.x, b.hi.y, b.hi.z));
                               })
        .def("positions",
             [](const MeshShape& m) {
                 size_t n = m.mesh().vertex_count();
                 Array<float> a({(py::ssize_t)n, (py::ssize_t)3});
                 std::copy(m.mesh().positions.begin(), m.mesh().positions.begin() + 3 * n, a.mutable_data());
                 return a;
             })
        .def("triangles",
             [](const MeshShape& m) {
                 size_t n = m.mesh().triangle_count();
                 Array<uint32_t> a({(py::ssize_t)n, (py::ssize_t)3});
                 std::copy(m.mesh().triangles.begin(), m.mesh().triangles.end(), a.mutable_data());
                 return a;
             })
        .def(
            "with_smooth_normals",
            [](const MeshShape& m) {
                Mesh copy = m.mesh();
                {
                    py::gil_scoped_release nogil;
                    generate_smooth_normals(copy);
                }
                return std::make_shared<MeshShape>(std::move(copy));
            },
            "A copy whose faces without vn get angle-weighted vertex normals")
        .def(
            "normals", [](const MeshShape& m) { return rows_of_3(m.mesh().normals); },
            "(K, 3) float32: the vn of the file, then any generated ones")
        .def(
            "normal_index", [](const MeshShape& m) { return rows_of_3(m.mesh().normal_index); },
            "(T, 3) uint32 normal of each triangle corner (0xffffffff: none); empty when no face has one")
        .def(
            "build",
            [](MeshShape& m) {
                py::gil_scoped_release nogil;
                m.bvh();
            },
            "Build the mesh's BVH now (otherwise on first use)");

    py::class_<AreaLightSet>(mod, "AreaLights",
                             "Emissive primitives as lights, built once a render (lights/area_light.h)")
        .def(py::init([](const Array<double>& rows, py::list meshes, py::object solids, const Scene* scene) {
                 auto built = std::make_shared<std::vector<AreaLight>>(area_lights_from(rows));
                 add_mesh_lights(meshes, *built);
                 if (!solids.is_none()) {
                     auto ids = solids.cast<Array<int32_t>>();
                     if (ids.ndim() != 1 || (size_t)ids.shape(0) != built->size())
                         throw py::value_error("solids: one per light (rows, then mesh instances) expected");
                     for (size_t i = 0; i < built->size(); ++i) (*built)[i].solid = ids.data()[i];
                 }
                 // A light on a moving analytic primitive moves with it (motion blur).
                 if (scene)
                     for (AreaLight& a : *built) {
                         Affine prim_from_world;
                         if (a.shape == AreaShape::Mesh) continue;
                         if (const Motion* m = scene->analytic_motion(a.solid, prim_from_world))
                             a.motion = std::make_shared<AreaLightMotion>(
                                 AreaLightMotion{*m, compose(prim_from_world, a.world_from_object)});
                     }
                 return AreaLightSet{built};
             }),
             py::arg("rows"), py::arg("meshes"), py::arg("solids") = py::none(), py::arg("scene") = nullptr,
             "rows (N, 14): kind (0 sphere, 5 disc, 6 rectangle), material, 3x4 world_from_object; meshes: "
             "(mesh, matrices (K, 3, 4), materials (K,)) tuples, each instance one light; solids: each "
             "light's primitive (SurfaceHit::solid), which the path tracer needs to weigh hits on it; scene: "
             "the committed core scene, whose moving primitives' lights then move with them")
        .def("__len__", [](const AreaLightSet& a) { return a.lights->size(); });

    py::class_<EnvironmentSampling>(
        mod, "EnvironmentSampling",
        "An environment image's importance sampling for the path tracer, built once a render")
        .def(py::init([](const Array<float>& env) {
                 EnvironmentSampling e{env};
                 Environment view = environment_view(e.image);
                 py::gil_scoped_release nogil;
                 e.sampler->build(view);
                 return e;
             }),
             py::arg("environment"));

    py::class_<CausticPhotons>(mod, "CausticPhotons",
                               "The caustic photon map of a render (integrators/photon.h), built once a render")
        .def(py::init([](Scene& scene, const AreaLightSet& lights, uint64_t photons, int max_depth, uint32_t seed,
                         int threads) {
                 PhotonSettings ps;
                 ps.photons = photons;
                 ps.max_depth = max_depth;
                 ps.seed = seed;
                 ps.threads = threads;
                 py::gil_scoped_release nogil;
                 scene.commit();
                 return CausticPhotons{trace_caustic_photons(scene, lights_or_none(lights.lights), ps)};
             }),
             py::arg("scene"), py::arg("area_lights"), py::arg("photons"), py::arg("max_depth"), py::arg("seed") = 0,
             py::arg("threads") = 0)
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

    py::class_<Scene>(mod, "Scene", "Flattened scene: every primitive in one Embree BVH")
        .def(py::init<>())
        .def(
            "add_shapes",
            [](Scene& s, const Array<int32_t>& kinds, const Array<double>& matrices, const Array<int32_t>& mats,
               py::object params_obj, py::object end_matrices) {
                auto xf = affines(matrices);
                auto xf_end = end_affines(end_matrices, xf.size());
                if ((size_t)kinds.size() != xf.size() || (size_t)mats.size() != xf.size())
                    throw py::value_error("kinds, matrices and materials differ in length");
                Array<double> params;
                size_t width = 0;
                if (!params_obj.is_none()) {
                    params = py::cast<Array<double>>(params_obj);
                    if (params.ndim() != 2 || (size_t)params.shape(0) != xf.size())
                        throw py::value_error("params must have shape (N, P)");
                    width = (size_t)params.shape(1);
                }
                for (size_t i = 0; i < xf.size(); ++i) {
                    int k = kinds.data()[i];
                    if (k < 0 || k > kLastSimpleShape) throw py::value_error("unknown shape kind " + std::to_string(k));
                    if ((size_t)shape_param_count((ShapeKind)k) > width)
                        throw py::value_error("shape kind " + std::to_string(k) + " needs " +
                                              std::to_string(shape_param_count((ShapeKind)k)) + " params a row");
                    s.add_analytic((ShapeKind)k, xf[i], mats.data()[i], width ? params.data() + i * width : nullptr,
                                   xf_end.empty() ? nullptr : &xf_end[i]);
                }
            },
            py::arg("kinds"), py::arg("matrices"), py::arg("materials"), py::arg("params") = py::none(),
            py::arg("end_matrices") = py::none(),
            "Analytic shapes; params (N, P) float64 carries a torus's tube radius (column 0) or a quadric's "
            "a..j and clip box min, max (16 columns); end_matrices, if given, are the world matrices at "
            "shutter close (motion blur; a row equal to its matrix is static)")
        .def(
            "add_csg",
            [](Scene& s, const Array<int32_t>& nodes, int root, const Array<int32_t>& leaf_kinds,
               const Array<double>& leaf_matrices, const Array<int32_t>& leaf_materials,
               const Array<double>& leaf_params, py::list leaf_meshes, const Array<double>& matrices,
               py::object end_matrices) {
                auto tree = std::make_unique<CsgTree>();
                if (nodes.ndim() != 2 || nodes.shape(1) != 3) throw py::value_error("nodes must have shape (K, 3)");
                for (py::ssize_t i = 0; i < nodes.shape(0); ++i) {
                    const int32_t* r = nodes.data() + 3 * i;
                    tree->nodes.push_back({r[0], r[1], r[2]});
                }
                tree->root = root;
                auto lx = affines(leaf_matrices);
                size_t nl = lx.size();
                if ((size_t)leaf_kinds.size() != nl || (size_t)leaf_materials.size() != nl ||
                    (size_t)py::len(leaf_meshes) != nl || leaf_params.ndim() != 2 || (size_t)leaf_params.shape(0) != nl)
                    throw py::value_error("leaf arrays differ in length");
                size_t width = (size_t)leaf_params.shape(1);
                for (size_t i = 0; i < nl; ++i) {
                    CsgLeaf leaf;
                    int k = leaf_kinds.data()[i];
                    if (k < -1 || k > kLastSimpleShape) throw py::value_error("unknown leaf kind " + std::to_string(k));
                    if (k < 0) {
                        leaf.mesh = leaf_meshes[i].cast<std::shared_ptr<MeshShape>>();
                    } else {
                        leaf.kind = (ShapeKind)k;
                        leaf.params.assign(leaf_params.data() + i * width, leaf_params.data() + (i + 1) * width);
                    }
                    leaf.material = leaf_materials.data()[i];
                    leaf.csg_from_leaf = lx[i];
                    tree->leaves.push_back(std::move(leaf));
                }
                auto xf = affines(matrices);
                auto xf_end = end_affines(end_matrices, xf.size());
                uint32_t id;
                {
                    py::gil_scoped_release nogil;  // builds the leaves' mesh BVHs
                    id = s.add_csg(std::move(tree));
                }
                for (size_t i = 0; i < xf.size(); ++i)
                    s.add_csg_instance(id, xf[i], xf_end.empty() ? nullptr : &xf_end[i]);
            },
            py::arg("nodes"), py::arg("root"), py::arg("leaf_kinds"), py::arg("leaf_matrices"),
            py::arg("leaf_materials"), py::arg("leaf_params"), py::arg("leaf_meshes"), py::arg("matrices"),
            py::arg("end_matrices") = py::none(),
            "One CSG solid placed at each of `matrices`. nodes rows are (op, a, b): op -1 a leaf (a = leaf "
            "index), 0 union, 1 intersection, 2 difference of nodes a and b. Leaf kind -1 is a mesh (from "
            "leaf_meshes); leaf_matrices take each leaf into the solid's frame")
        .def(
            "add_mesh_instances",
            [](Scene& s, std::shared_ptr<MeshShape> mesh, const Array<double>& matrices, const Array<int32_t>& mats,
               py::object end_matrices) {
                auto xf = affines(matrices);
                auto xf_end = end_affines(end_matrices, xf.size());
                if ((size_t)mats.size() != xf.size()) throw py::value_error("matrices and materials differ in length");
                for (size_t i = 0; i < xf.size(); ++i)
                    s.add_mesh_instance(mesh, xf[i], mats.data()[i], xf_end.empty() ? nullptr : &xf_end[i]);
            },
            py::arg("mesh"), py::arg("matrices"), py::arg("materials"), py::arg("end_matrices") = py::none(),
            "Instances of a mesh; end_matrices as in add_shapes (motion-blurred Embree instances)")
        .def("set_materials",
             [](Scene& s, const Array<double>& rows) {
                 // The classic 10 columns (kd ks shininess reflect) or the full row; missing
                 // columns keep Material's defaults.
                 if (rows.ndim() != 2 ||
                     (rows.shape(1) != Material::kFields && rows.shape(1) != Material::kClassicFields &&
                      rows.shape(1) != Material::kDielectricFields))
                     throw py::value_error("materials must have shape (M, " + std::to_string(Material::kFields) +
                                           "), (M, " + std::to_string(Material::kDielectricFields) + ") or (M, " +
                                           std::to_string(Material::kClassicFields) + ")");
                 s.materials.clear();
                 auto r = rows.unchecked<2>();
                 for (py::ssize_t i = 0; i < rows.shape(0); ++i) {
                     Material m;
                     m.kd = {r(i, 0), r(i, 1), r(i, 2)};
                     m.ks = {r(i, 3), r(i, 4), r(i, 5)};
                     m.shininess = r(i, 6);
                     m.reflect = {r(i, 7), r(i, 8), r(i, 9)};
                     if (rows.shape(1) >= Material::kDielectricFields) {
                         m.transmit = {r(i, 10), r(i, 11), r(i, 12)};
                         m.ior = r(i, 13);
                         m.absorption = {r(i, 14), r(i, 15), r(i, 16)};
                         m.texture = (int32_t)r(i, 17);
                         m.bump = (int32_t)r(i, 18);
                         m.bump_strength = r(i, 19);
                     }
                     if (rows.shape(1) == Material::kFields) {
                         m.emission = {r(i, 20), r(i, 21), r(i, 22)};
                         m.roughness = std::clamp(r(i, 23), 0.0, 1.0);
                         m.light_samples = std::max(1, (int)r(i, 24));
                         m.glossy_samples = std::clamp((int)r(i, 25), 1, kMaxGlossySamples);
                     }
                     if (!(m.ior > 0)) throw py::value_error("material " + std::to_string(i) + ": ior must be > 0");
                     s.materials.push_back(m);
                 }
             })
        .def(
            "set_textures",
            [](Scene& s, py::list textures) {
                s.textures.clear();
                for (py::handle t : textures) s.textures.push_back(texture_from(t.cast<py::dict>()));
            },
            py::arg("textures"), "Textures as dicts (raytracer/textures: kind, scale, offset, a, b, ..., levels)")
        .def("set_lights",
             [](Scene& s, const Array<double>& rows) {
                 if (rows.ndim() != 2 ||
                     (rows.shape(1) != PointLight::kFields && rows.shape(1) != PointLight::kFields + 2))
                     throw py::value_error("lights must have shape (L, 9) or (L, 11)");
                 s.lights.clear();
                 auto r = rows.unchecked<2>();
                 for (py::ssize_t i = 0; i < rows.shape(0); ++i) {
                     PointLight l;
                     l.position = {r(i, 0), r(i, 1), r(i, 2)};
                     l.colour = {r(i, 3), r(i, 4), r(i, 5)};
                     l.c0 = r(i, 6);
                     l.c1 = r(i, 7);
                     l.c2 = r(i, 8);
                     if (rows.shape(1) > PointLight::kFields) {  // a spherical light: radius, samples
                         l.radius = r(i, 9);
                         l.samples = std::max(1, (int)r(i, 10));
                     }
                     s.lights.push_back(l);
                 }
             })
        .def(
            "commit",
            [](Scene& s) {
                py::gil_scoped_release nogil;
                s.commit();
            },
            "Build the BVH over everything added")
        .def_property_readonly("analytic_count", &Scene::analytic_count)
        .def_property_readonly("instance_count", &Scene::instance_count)
        .def_property_readonly("moving_count", &Scene::moving_count)
        .def(
            "intersect",
            [](Scene& s, const Array<double>& origins, const Array<double>& directions) {
                std::vector<Ray> rays = rays_from(origins, directions);
                size_t n = rays.size();
                std::vector<Hit> hits(n);
                Array<double> t({(py::ssize_t)n}), normal({(py::ssize_t)n, (py::ssize_t)3});
                Array<int32_t> material({(py::ssize_t)n});
                {
                    py::gil_scoped_release nogil;
                    intersect_stream(s.handle(), rays.data(), n, hits.data(), false);
                }
                for (size_t i = 0; i < n; ++i) {
                    double* nrm = normal.mutable_data() + 3 * i;
                    if (!hits[i].hit()) {
                        t.mutable_data()[i] = INFINITY;
                        nrm[0] = nrm[1] = nrm[2] = 0;
                        material.mutable_data()[i] = -1;
                        continue;
                    }
                    SurfaceHit sh = s.surface(rays[i], hits[i]);
                    t.mutable_data()[i] = hits[i].t;
                    nrm[0] = sh.ng.x;
                    nrm[1] = sh.ng.y;
                    nrm[2] = sh.ng.z;
                    material.mutable_data()[i] = sh.material;
                }
                return py::make_tuple(t, normal, material);
            },
            py::arg("origins"), py::arg("directions"),
            "Closest hits along rays (directions are normalised): t, geometric normal facing the ray, "
            "material index; t = inf and material -1 where nothing is hit")
        .def(
            "surface_info",
            [](Scene& s, const Array<double>& origins, const Array<double>& directions, py::object time) {
                std::vector<Ray> rays = rays_from(origins, directions);
                size_t n = rays.size();
                // One time for every ray, or one each: the shutter fraction in [0, 1].
                Array<float> times = py::cast<Array<float>>(time);
                if (times.ndim() > 1 || (times.ndim() == 1 && (size_t)times.size() != n))
                    throw py::value_error("time must be a number or have shape (N,)");
                for (size_t i = 0; i < n; ++i) {
                    float tm = times.data()[times.ndim() == 1 ? i : 0];
                    if (!(tm >= 0 && tm <= 1)) throw py::value_error("time must be within [0, 1]");
                    rays[i].time = tm;
                }
                std::vector<Hit> hits(n);
                {
                    py::gil_scoped_release nogil;
                    s.commit();
                    intersect_stream(s.handle(), rays.data(), n, hits.data(), false);
                }
                auto vecs = [n]() { return Array<double>({(py::ssize_t)n, (py::ssize_t)3}); };
                Array<double> t({(py::ssize_t)n}), uv({(py::ssize_t)n, (py::ssize_t)2});
                Array<double> p = vecs(), ng = vecs(), ns = vecs(), dpdu = vecs(), dpdv = vecs(), pobj = vecs();
                Array<int32_t> material({(py::ssize_t)n});
                Array<bool> front({(py::ssize_t)n});
                auto put = [](Array<double>& a, size_t i, const Vec3& v) {
                    double* q = a.mutable_data() + 3 * i;
                    q[0] = v.x;
                    q[1] = v.y;
                    q[2] = v.z;
                };
                for (size_t i = 0; i < n; ++i) {
                    SurfaceHit sh;
                    bool hit = hits[i].hit();
                    if (hit)
                        sh = s.surface(rays[i], hits[i]);
                    else
                        sh.p = sh.ng = sh.ns = sh.p_obj = Vec3(NAN, NAN, NAN), sh.material = -1, sh.u = sh.v = NAN;
                    t.mutable_data()[i] = hit ? hits[i].t : INFINITY;
                    put(p, i, sh.p);
                    put(ng, i, sh.ng);
                    put(ns, i, sh.ns);
                    put(dpdu, i, sh.dpdu);
                    put(dpdv, i, sh.dpdv);
                    put(pobj, i, sh.p_obj);
                    uv.mutable_data()[2 * i] = sh.u;
                    uv.mutable_data()[2 * i + 1] = sh.v;
                    material.mutable_data()[i] = sh.material;
                    front.mutable_data()[i] = hit && sh.front;
                }
                py::dict d;
                d["t"] = t;
                d["p"] = p;
                d["ng"] = ng;
                d["ns"] = ns;
                d["uv"] = uv;
                d["dpdu"] = dpdu;
                d["dpdv"] = dpdv;
                d["p_obj"] = pobj;
                d["material"] = material;
                d["front"] = front;
                return d;
            },
            py::arg("origins"), py::arg("directions"), py::arg("time") = 0.0,
            "Everything shading sees at the closest hit along each ray at shutter fraction `time` (a number "
            "or one a ray, in [0, 1]), as a dict of arrays: t, p, "
            "ng (facing the ray), ns, uv, dpdu, dpdv, p_obj, material, front (arrived from outside); "
            "t = inf, material -1 and NaNs where nothing is hit");

    mod.def(
        "glossy_directions",
        [](std::vector<double> d, std::vector<double> n, double roughness, const Array<double>& u, bool transmit,
           double eta) {
            if (u.ndim() != 2 || u.shape(1) != 2) throw py::value_error("u must have shape (N, 2)");
            Vec3 dv = normalize(vec3(d, "d")), nv = normalize(vec3(n, "n"));
            Vec3 perfect;
            if (transmit && !refract(dv, nv, eta, perfect)) throw py::value_error("total internal reflection");
            py::array_t<double> out({(py::ssize_t)u.shape(0), (py::ssize_t)3});
            auto o = out.mutable_unchecked<2>();
            auto uu = u.unchecked<2>();
            double alpha = glossy_alpha(roughness);
            for (py::ssize_t i = 0; i < u.shape(0); ++i) {
                Vec3 r = transmit ? glossy_refract(dv, nv, nv, eta, alpha, uu(i, 0), uu(i, 1), perfect)
                                  : glossy_reflect(dv, nv, nv, alpha, uu(i, 0), uu(i, 1));
                o(i, 0) = r.x, o(i, 1) = r.y, o(i, 2) = r.z;
            }
            return out;
        },
        py::arg("d"), py::arg("n"), py::arg("roughness"), py::arg("u"), py::arg("transmit") = false,
        py::arg("eta") = 1.0,
        "The glossy lobe's directions (shading/glossy.h) for incident unit d off normal n, one per row of "
        "sampler values u (N, 2); transmit: the refracted lobe with eta = eta_i / eta_t (tests).");

    mod.def(
        "sample_area_light",
        [](const Array<double>& row, std::vector<double> p, const Array<double>& u) {
            if (row.ndim() != 1 || row.shape(0) != 14) throw py::value_error("row must have 14 values");
            Affine m;
            for (int a = 0; a < 3; ++a)
                for (int b = 0; b < 4; ++b) m.m[a][b] = row.data()[2 + 4 * a + b];
            AreaLight al = make_area_light((AreaShape)(int)row.data()[0], 0, m);
            Vec3 pv = vec3(p, "p");
            py::array_t<double> out({(py::ssize_t)u.shape(0), (py::ssize_t)5});
            auto o = out.mutable_unchecked<2>();
            auto uu = u.unchecked<2>();
            for (py::ssize_t i = 0; i < u.shape(0); ++i) {
                EmitterSample e{{0, 0, 0}, 0, 0};
                bool ok = sample_area_light(al, pv, uu(i, 0), uu(i, 1), e);
                o(i, 0) = e.dir.x, o(i, 1) = e.dir.y, o(i, 2) = e.dir.z, o(i, 3) = e.dist, o(i, 4) = ok ? e.weight : 0;
            }
            return out;
        },
        py::arg("row"), py::arg("p"), py::arg("u"),
        "Samples of one area light row (kind, material, 3x4 matrix) seen from p: (N, 5) direction, distance, "
        "solid-angle weight (0 where the sample does not count) (tests).");

    mod.def(
        "render_whitted",
        [](Scene& scene, py::dict camera, const Array<float>& film, py::dict options, py::object out_obj,
           py::object ids_obj, py::object aov_obj) {
            Camera cam = camera_from(camera);
            WhittedSettings st;
            st.ambient = vec3(options["ambient"].cast<std::vector<double>>(), "ambient");
            st.background_top = vec3(options["background_top"].cast<std::vector<double>>(), "background_top");
            st.background_bottom = vec3(options["background_bottom"].cast<std::vector<double>>(), "background_bottom");
            read_trace_options(options, scene, st);
            Array<float> env;  // kept alive for the whole trace
            st.environment = environment_of(options, env);
            RenderBuffers b(film, out_obj, ids_obj, aov_obj);
            RayCounts counts;
            {
                py::gil_scoped_release nogil;
                scene.commit();
                counts = render_whitted(scene, cam, b.batch, st, b.radiance.mutable_data(), b.aov);
            }
            return py::make_tuple(b.radiance, ray_counts(counts));
        },
        py::arg("scene"), py::arg("camera"), py::arg("film_xy"), py::arg("options"), py::arg("out") = py::none(),
        py::arg("ids") = py::none(), py::arg("aov") = py::none(),
        "Whitted-trace one sample per film row ((N,2) x, y or (N,5) x, y, lens u, v, time); returns "
        "(radiance float32 (N,3), ray counts). `out`, if given, receives the radiance and is returned; "
        "`ids` (N,2) uint32 pixel, sample index name each sample for the core's own dimensions; "
        "`aov`, a float32 (N,7) array, receives albedo, normal, distance of the primary hit.");

    // The physical reading of one material (shading/bsdf.h), for tests: a Bsdf built from
    // the fields as gr.material{} names them, with ng = n.
    auto bsdf_of = [](py::dict m, const Vec3& n, const Vec3& wo, double eta_i, double eta_t, bool radiance) {
        Material mat;
        auto rgb = [&](const char* k, Vec3 d) { return m.contains(k) ? vec3(m[k].cast<std::vector<double>>(), k) : d; };
        mat.kd = rgb("kd", {0.5, 0.5, 0.5});
        mat.ks = rgb("ks", {0, 0, 0});
        mat.reflect = rgb("reflect", {0, 0, 0});
        mat.transmit = rgb("transmit", {0, 0, 0});
        if (m.contains("shininess")) mat.shininess = m["shininess"].cast<double>();
        if (m.contains("roughness")) mat.roughness = m["roughness"].cast<double>();
        return Bsdf(mat, mat.kd, n, n, wo, eta_i, eta_t, radiance);
    };
    mod.def(
        "bsdf_eval",
        [bsdf_of](py::dict material, std::vector<double> n, std::vector<double> wo, const Array<double>& wi,
                  double eta_i, double eta_t, bool radiance) {
            Bsdf b = bsdf_of(material, normalize(vec3(n, "n")), normalize(vec3(wo, "wo")), eta_i, eta_t, radiance);
            if (wi.ndim() != 2 || wi.shape(1) != 3) throw py::value_error("wi must have shape (N, 3)");
            py::array_t<double> out({(py::ssize_t)wi.shape(0), (py::ssize_t)4});
            auto o = out.mutable_unchecked<2>();
            auto w = wi.unchecked<2>();
            for (py::ssize_t i = 0; i < wi.shape(0); ++i) {
                double pdf;
                Vec3 f = b.eval(Vec3(w(i, 0), w(i, 1), w(i, 2)), pdf);
                o(i, 0) = f.x, o(i, 1) = f.y, o(i, 2) = f.z, o(i, 3) = pdf;
            }
            return out;
        },
        py::arg("material"), py::arg("n"), py::arg("wo"), py::arg("wi"), py::arg("eta_i") = 1.0, py::arg("eta_t") = 1.5,
        py::arg("radiance") = true,
        "(N, 4): f |cos theta_i| (RGB) of the material's continuous lobes for each unit wi, and the density "
        "with which bsdf_sample draws wi through them (shading/bsdf.h; tests)");
    mod.def(
        "bsdf_sample",
        [bsdf_of](py::dict material, std::vector<double> n, std::vector<double> wo, const Array<double>& u,
                  double eta_i, double eta_t, bool radiance) {
            Bsdf b = bsdf_of(material, normalize(vec3(n, "n")), normalize(vec3(wo, "wo")), eta_i, eta_t, radiance);
            if (u.ndim() != 2 || u.shape(1) != 3) throw py::value_error("u must have shape (N, 3): lobe, u1, u2");
            py::array_t<double> out({(py::ssize_t)u.shape(0), (py::ssize_t)10});
            auto o = out.mutable_unchecked<2>();
            auto uu = u.unchecked<2>();
            for (py::ssize_t i = 0; i < u.shape(0); ++i) {
                BsdfSample bs;
                bool ok = b.sample(uu(i, 0), uu(i, 1), uu(i, 2), bs);
                for (int k = 0; k < 10; ++k) o(i, k) = 0;
                if (!ok) continue;
                o(i, 0) = bs.wi.x, o(i, 1) = bs.wi.y, o(i, 2) = bs.wi.z;
                o(i, 3) = bs.weight.x, o(i, 4) = bs.weight.y, o(i, 5) = bs.weight.z;
                o(i, 6) = bs.pdf, o(i, 7) = bs.delta ? 1 : 0, o(i, 8) = bs.transmitted ? 1 : 0, o(i, 9) = 1;
            }
            return out;
        },
        py::arg("material"), py::arg("n"), py::arg("wo"), py::arg("u"), py::arg("eta_i") = 1.0, py::arg("eta_t") = 1.5,
        py::arg("radiance") = true,
        "(N, 10) per sampler triple (lobe, u1, u2): wi xyz, weight f|cos|/pdf RGB, pdf (0 for a delta lobe), "
        "delta, transmitted, ok (0: no sample, the rest zero) (shading/bsdf.h; tests)");
    mod.def("power_heuristic", &power_heuristic, py::arg("a"), py::arg("b"),
            "The MIS weight of a strategy of density a against one of density b (lights/light_sampler.h)");

    mod.def(
        "render_path",
        [](Scene& scene, py::dict camera, const Array<float>& film, py::dict options, py::object out_obj,
           py::object ids_obj, py::object aov_obj) {
            Camera cam = camera_from(camera);
            PathSettings st;
            st.background.top = vec3(options["background_top"].cast<std::vector<double>>(), "background_top");
            st.background.bottom = vec3(options["background_bottom"].cast<std::vector<double>>(), "background_bottom");
            st.background.up = cam.up;
            read_trace_options(options, scene, st);
            if (options.contains("rr_depth")) st.rr_depth = options["rr_depth"].cast<int>();
            Array<float> env;
            st.background.environment = environment_of(options, env);
            std::shared_ptr<EnvironmentSampler> env_sampler;  // held for the trace
            if (options.contains("environment_sampler") && !options["environment_sampler"].is_none()) {
                env_sampler = options["environment_sampler"].cast<const EnvironmentSampling&>().sampler;
                st.background.sampler = env_sampler.get();
            }
            if (options.contains("caustics") && !options["caustics"].is_none()) {
                st.caustics = options["caustics"].cast<const CausticPhotons&>().map;
                st.photon_k = options["photon_k"].cast<int>();
            }
            RenderBuffers b(film, out_obj, ids_obj, aov_obj);
            RayCounts counts;
            {
                py::gil_scoped_release nogil;
                scene.commit();
                counts = render_path(scene, cam, b.batch, st, b.radiance.mutable_data(), b.aov);
            }
            return py::make_tuple(b.radiance, ray_counts(counts));
        },
        py::arg("scene"), py::arg("camera"), py::arg("film_xy"), py::arg("options"), py::arg("out") = py::none(),
        py::arg("ids") = py::none(), py::arg("aov") = py::none(),
        "Path-trace one sample per film row (integrators/path.h); arguments and result as render_whitted. "
        "options: max_depth (longest path in segments), rr_depth, background, seed, sampler, area_lights.");

    mod.def(
        "film_add",
        [](int kind, double radius, const Array<float>& film, const Array<float>& radiance, py::object aov_obj,
           int width, int y_begin, int y_end, py::object accum, py::object stats, py::object aov_accum) {
            if (kind < 0 || kind > 3) throw py::value_error("unknown filter kind");
            if (!(radius > 0) || radius > 31.5) throw py::value_error("filter radius must be in (0, 31.5]");
            SampleBatch b = sample_batch(film);
            if (radiance.ndim() != 2 || radiance.shape(1) != 3 || (size_t)radiance.shape(0) != b.count)
                throw py::value_error("radiance must have shape (N, 3)");
            Array<float> aov;
            if (!aov_obj.is_none()) {
                aov = aov_obj.cast<Array<float>>();
                if (aov.ndim() != 2 || aov.shape(1) != kAovFloats || (size_t)aov.shape(0) != b.count)
                    throw py::value_error("aov must have shape (N, 7)");
            }
            if (width < 1 || y_end <= y_begin) throw py::value_error("empty film rows");
            size_t pixels = (size_t)width * (size_t)(y_end - y_begin);
            FilmRows rows;
            rows.width = width;
            rows.y_begin = y_begin;
            rows.y_end = y_end;
            rows.accum = double_buffer(accum, 4 * pixels, "accum");
            if (!rows.accum) throw py::value_error("accum is required");
            rows.stats = double_buffer(stats, 3 * pixels, "stats");
            rows.aov = double_buffer(aov_accum, 8 * pixels, "aov_accum");
            Filter f = Filter::make((FilterKind)kind, radius);
            py::gil_scoped_release nogil;
            film_add(f, b.film, b.stride, radiance.data(), aov_obj.is_none() ? nullptr : aov.data(), b.count, rows);
        },
        py::arg("kind"), py::arg("radius"), py::arg("film"), py::arg("radiance"), py::arg("aov"), py::arg("width"),
        py::arg("y_begin"), py::arg("y_end"), py::arg("accum"), py::arg("stats") = py::none(),
        py::arg("aov_accum") = py::none(),
        "Splat samples into film rows y_begin..y_end (film/film.h); the sums are float64 buffers "
        "updated in place, samples taken in order");

    mod.def(
        "filter_weight",
        [](int kind, double radius, const Array<double>& x) {
            if (kind < 0 || kind > 3) throw py::value_error("unknown filter kind");
            Filter f = Filter::make((FilterKind)kind, radius);
            Array<double> w({x.size()});
            for (py::ssize_t i = 0; i < x.size(); ++i) w.mutable_data()[i] = f.weight(x.data()[i]);
            return w;
        },
        py::arg("kind"), py::arg("radius"), py::arg("x"), "The normalised 1-D filter profile at offsets x (pixels)");

    mod.def(
        "sample_values",
        [](int kind, uint32_t seed, const Array<uint32_t>& pixels, const Array<uint32_t>& samples, uint32_t dim) {
            if (pixels.size() != samples.size()) throw py::value_error("pixels and samples differ in length");
            Array<float> u({pixels.size()});
            for (py::ssize_t i = 0; i < pixels.size(); ++i)
                u.mutable_data()[i] = sample_value((SamplerKind)kind, seed, pixels.data()[i], samples.data()[i], dim);
            return u;
        },
        py::arg("kind"), py::arg("seed"), py::arg("pixels"), py::arg("samples"), py::arg("dim"),
        "sampling/sampler.h's u(seed, pixel, sample, dim): 0 stratified's uniforms, 1 Owen-scrambled Sobol");

    mod.def(
        "sobol_block_values",
        [](uint32_t seed, const Array<uint32_t>& pixels, const Array<uint32_t>& samples, uint32_t group) {
            if (pixels.size() != samples.size()) throw py::value_error("pixels and samples differ in length");
            const size_t n = (size_t)pixels.size();
            Array<float> u({(size_t)4, n});
            float* out = u.mutable_data();
            for (size_t b = 0; b < n; b += kSobolBlock)
                sobol_group_block(seed, pixels.data() + b, samples.data() + b, std::min(kSobolBlock, n - b), group,
                                  out + b, n);
            return u;
        },
        py::arg("seed"), py::arg("pixels"), py::arg("samples"), py::arg("group"),
        "Dimensions 4 group .. 4 group + 3 as the path tracer draws them, a block of samples at once "
        "(sobol_group_block): shape (4, N), for tests against sample_values");

    mod.def(
        "camera_samples",
        [](int kind, uint32_t seed, int width, uint32_t spp, const Array<uint32_t>& pixels, uint32_t first,
           uint32_t per_pixel, py::object film_obj, py::object ids_obj, int threads, int dims) {
            if (kind < 0 || kind > 1) throw py::value_error("unknown sampler kind");
            if (dims != 2 && dims != 4 && dims != 5) throw py::value_error("dims must be 2, 4 or 5");
            if (width < 1 || spp < 1 || per_pixel < 1) throw py::value_error("width, spp and per_pixel must be >= 1");
            size_t n = (size_t)pixels.size() * per_pixel;
            auto film = output_array<float>(film_obj, n, 5, "film");
            auto ids = output_array<uint32_t>(ids_obj, n, 2, "ids");
            CameraSampleRequest req;
            req.kind = (SamplerKind)kind;
            req.seed = seed;
            req.width = width;
            req.spp = spp;
            req.pixels = pixels.data();
            req.pixel_count = (size_t)pixels.size();
            req.first = first;
            req.per_pixel = per_pixel;
            req.threads = threads;
            req.dims = dims;
            float* f = film.mutable_data();
            uint32_t* d = ids.mutable_data();
            {
                py::gil_scoped_release nogil;
                camera_samples(req, f, d);
            }
            return py::make_tuple(film, ids);
        },
        py::arg("kind"), py::arg("seed"), py::arg("width"), py::arg("spp"), py::arg("pixels"), py::arg("first"),
        py::arg("per_pixel"), py::arg("film") = py::none(), py::arg("ids") = py::none(), py::arg("threads") = 0,
        py::arg("dims") = 5,
        "Camera dimensions of samples first..first+per_pixel-1 of each pixel (sampling/camera_samples.h): "
        "film (N,5) float32 x, y, lens u, v, time u; ids (N,2) uint32 pixel, sample");

    mod.def(
        "camera_rays",
        [](py::dict camera, const Array<float>& film) {
            Camera cam = camera_from(camera);
            SampleBatch b = sample_batch(film);
            Array<double> o({(py::ssize_t)b.count, (py::ssize_t)3}), d({(py::ssize_t)b.count, (py::ssize_t)3});
            Array<bool> ok({(py::ssize_t)b.count});
            for (size_t i = 0; i < b.count; ++i) {
                const float* f = b.film + (size_t)b.stride * i;
                Ray r{};
                bool valid = cam.generate(f[0], f[1], b.stride >= 4 ? f[2] : 0.5, b.stride >= 4 ? f[3] : 0.5, r);
                ok.mutable_data()[i] = valid;
                double* po = o.mutable_data() + 3 * i;
                double* pd = d.mutable_data() + 3 * i;
                po[0] = r.o.x, po[1] = r.o.y, po[2] = r.o.z;
                pd[0] = r.d.x, pd[1] = r.d.y, pd[2] = r.d.z;
            }
            return py::make_tuple(o, d, ok);
        },
        py::arg("camera"), py::arg("film"), "The camera's rays for film samples: origins, directions, valid");

    mod.def(
        "trace_primary_bare",
        [](Scene& scene, py::dict camera, const Array<float>& film_xy, int threads) {
            // The benchmark's yardstick: the same primary rays, closest hit only, no shading,
            // through the same packet stream the integrators use.
            Camera cam = camera_from(camera);
            const float* xy = film_pointer(film_xy);
            size_t n = (size_t)film_xy.shape(0);
            std::atomic<uint64_t> hit_count{0};
            double seconds;
            {
                py::gil_scoped_release nogil;
                scene.commit();
                auto t0 = std::chrono::steady_clock::now();
                const size_t chunk = 256;
                parallel_for((n + chunk - 1) / chunk, threads, [&](size_t c, int) {
                    size_t b = c * chunk, m = std::min(chunk, n - b);
                    Ray rays[chunk];
                    Hit hits[chunk];
                    for (size_t i = 0; i < m; ++i)
                        rays[i] = {cam.eye, cam.direction(xy[2 * (b + i)], xy[2 * (b + i) + 1]), INFINITY};
                    intersect_stream(scene.handle(), rays, m, hits, true);
                    uint64_t k = 0;
                    for (size_t i = 0; i < m; ++i) k += hits[i].hit();
                    hit_count += k;
                });
                seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
            }
            return py::make_tuple((uint64_t)n, (uint64_t)hit_count, seconds);
        },
        py::arg("scene"), py::arg("camera"), py::arg("film_xy"), py::arg("threads") = 0,
        "Primary rays through Embree with no shading: (rays, hits, seconds)");

    mod.def("default_threads", []() { return resolve_threads(0); });

    // The shading building blocks, for tests against closed forms.
    mod.def("fresnel_dielectric", py::vectorize(fresnel_dielectric), py::arg("cos_i"), py::arg("eta_i"),
            py::arg("eta_t"), "Exact unpolarised Fresnel reflectance of a smooth dielectric interface");
    mod.def(
        "refract",
        [](const std::vector<double>& d, const std::vector<double>& n, double eta) -> py::object {
            Vec3 out;
            if (!refract(normalize(vec3(d, "d")), normalize(vec3(n, "n")), eta, out)) return py::none();
            return py::make_tuple(out.x, out.y, out.z);
        },
        py::arg("d"), py::arg("n"), py::arg("eta"),
        "Snell refraction of direction d at normal n (facing d), eta = eta_i / eta_t; None on total internal "
        "reflection");
    mod.def(
        "texture_lookup",
        [](py::dict tex, const Array<double>& uv, const Array<double>& p_obj, const Array<double>& footprint,
           const Array<double>& area) {
            Texture t = texture_from(tex);
            size_t n = (size_t)uv.shape(0);
            if (uv.ndim() != 2 || uv.shape(1) != 2 || p_obj.ndim() != 2 || p_obj.shape(1) != 3 ||
                (size_t)p_obj.shape(0) != n || (size_t)footprint.size() != n || (size_t)area.size() != n)
                throw py::value_error("uv (N, 2), p_obj (N, 3), footprint (N,), area (N,) expected");
            Array<double> colour({(py::ssize_t)n, (py::ssize_t)3}), lod({(py::ssize_t)n});
            for (size_t i = 0; i < n; ++i) {
                // Solid textures in world space read the same point: the test frame is the world.
                TextureQuery q{uv.data()[2 * i], uv.data()[2 * i + 1], row3(p_obj, i),
                               row3(p_obj, i),   footprint.data()[i],  area.data()[i]};
                Vec3 c = evaluate(t, q);
                double* o = colour.mutable_data() + 3 * i;
                o[0] = c.x;
                o[1] = c.y;
                o[2] = c.z;
                lod.mutable_data()[i] = mip_level(t, q);
            }
            return py::make_tuple(colour, lod);
        },
        py::arg("texture"), py::arg("uv"), py::arg("p_obj"), py::arg("footprint"), py::arg("area"),
        "Evaluate a texture at N points as the integrator does: (colour (N, 3), mip level (N,))");
    mod.def(
        "bump_normal",
        [](py::dict tex, double strength, const std::vector<double>& n, const std::vector<double>& dpdu,
           const std::vector<double>& dpdv, double u, double v, double lod) {
            Texture t = texture_from(tex);
            Vec3 r =
                bump_normal(t, strength, normalize(vec3(n, "n")), vec3(dpdu, "dpdu"), vec3(dpdv, "dpdv"), u, v, lod);
            return py::make_tuple(r.x, r.y, r.z);
        },
        py::arg("texture"), py::arg("strength"), py::arg("n"), py::arg("dpdu"), py::arg("dpdv"), py::arg("u"),
        py::arg("v"), py::arg("lod") = 0.0, "The bumped shading normal the integrator uses");

    // --- Environment importance sampling and the photon map (tests) ---
    auto dirs_of = [](const Array<double>& d, const char* what) {
        if (d.ndim() != 2 || d.shape(1) != 3) throw py::value_error(std::string(what) + " must have shape (N, 3)");
        return (size_t)d.shape(0);
    };
    mod.def(
        "environment_sample",
        [](const Array<float>& env, const Array<double>& u) {
            if (u.ndim() != 2 || u.shape(1) != 2) throw py::value_error("u must have shape (N, 2)");
            Environment e = environment_view(env);
            size_t n = (size_t)u.shape(0);
            Array<double> out({(py::ssize_t)n, (py::ssize_t)4});
            double* o = out.mutable_data();
            const double* uu = u.data();
            {
                py::gil_scoped_release nogil;
                EnvironmentSampler s;
                s.build(e);
                for (size_t i = 0; i < n; ++i) {
                    double pdf;
                    Vec3 d = s.sample(uu[2 * i], uu[2 * i + 1], pdf);
                    o[4 * i] = d.x, o[4 * i + 1] = d.y, o[4 * i + 2] = d.z, o[4 * i + 3] = pdf;
                }
            }
            return out;
        },
        py::arg("env"), py::arg("u"),
        "Importance-sample an (H, W, 3) float32 environment (lights/environment_sampling.h) with sampler "
        "values u (N, 2) in [0, 1): (N, 4) direction x, y, z and its solid-angle pdf (tests).");
    mod.def(
        "environment_pdf",
        [dirs_of](const Array<float>& env, const Array<double>& dirs) {
            Environment e = environment_view(env);
            size_t n = dirs_of(dirs, "dirs");
            Array<double> out({(py::ssize_t)n});
            double* o = out.mutable_data();
            {
                py::gil_scoped_release nogil;
                EnvironmentSampler s;
                s.build(e);
                for (size_t i = 0; i < n; ++i) o[i] = s.pdf(row3(dirs, i));
            }
            return out;
        },
        py::arg("env"), py::arg("dirs"),
        "Solid-angle pdf of environment_sample producing each unit direction (tests).");
    mod.def(
        "environment_mean_luminance",
        [](const Array<float>& env) {
            Environment e = environment_view(env);
            EnvironmentSampler s;
            {
                py::gil_scoped_release nogil;
                s.build(e);
            }
            return s.mean_luminance();
        },
        py::arg("env"), "Solid-angle mean over the sphere of the lookup's luminance (tests).");
    mod.def(
        "environment_lookup",
        [dirs_of](const Array<float>& env, const Array<double>& dirs) {
            Environment e = environment_view(env);
            size_t n = dirs_of(dirs, "dirs");
            Array<double> out({(py::ssize_t)n, (py::ssize_t)3});
            double* o = out.mutable_data();
            {
                py::gil_scoped_release nogil;
                for (size_t i = 0; i < n; ++i) {
                    Vec3 c = e.lookup(row3(dirs, i));
                    o[3 * i] = c.x, o[3 * i + 1] = c.y, o[3 * i + 2] = c.z;
                }
            }
            return out;
        },
        py::arg("env"), py::arg("dirs"), "Environment::lookup (bilinear) for each direction: (N, 3) (tests).");
    mod.def(
        "photon_knn",
        [dirs_of](const Array<double>& points, const Array<double>& queries, int k, double max_radius, int threads,
                  bool with_r2) {
            size_t n = dirs_of(points, "points"), m = dirs_of(queries, "queries");
            if (k < 1) throw py::value_error("k must be at least 1, got " + std::to_string(k));
            if (!(max_radius >= 0)) throw py::value_error("max_radius must be >= 0");
            Array<int64_t> idx({(py::ssize_t)m, (py::ssize_t)k});
            Array<double> d2({(py::ssize_t)m, (py::ssize_t)k});
            int64_t* oi = idx.mutable_data();
            double* od = d2.mutable_data();
            Array<double> radius2({(py::ssize_t)m});
            double* orr = radius2.mutable_data();
            {
                py::gil_scoped_release nogil;
                // The photon's power carries its row in `points` through build()'s reordering.
                std::vector<Photon> ph(n);
                for (size_t i = 0; i < n; ++i) ph[i] = {row3(points, i), {(double)i, 0, 0}, {0, 0, 1}};
                PhotonMap map;
                map.build(std::move(ph));
                double max_r2 = max_radius * max_radius;
                threads = resolve_threads(threads);
                std::vector<std::vector<uint32_t>> scratch(threads);
                for (auto& s : scratch) s.reserve(k);
                const size_t chunk = 256;
                parallel_for((m + chunk - 1) / chunk, threads, [&](size_t c, int worker) {
                    std::vector<uint32_t>& out = scratch[worker];
                    for (size_t q = c * chunk; q < std::min(m, (c + 1) * chunk); ++q) {
                        double r2;
                        Vec3 x = row3(queries, q);
                        map.knn(x, k, max_r2, out, r2);
                        orr[q] = r2;
                        for (int j = 0; j < k; ++j) {
                            bool have = (size_t)j < out.size();
                            const Photon* p = have ? &map.photons()[out[j]] : nullptr;
                            oi[q * k + j] = have ? (int64_t)p->power.x : -1;
                            od[q * k + j] = have ? dot(p->p - x, p->p - x) : INFINITY;
                        }
                    }
                });
            }
            if (with_r2) return py::tuple(py::make_tuple(idx, d2, radius2));
            return py::tuple(py::make_tuple(idx, d2));
        },
        py::arg("points"), py::arg("queries"), py::arg("k"), py::arg("max_radius") = INFINITY, py::arg("threads") = 0,
        py::arg("with_r2") = false,
        "k nearest of points (N, 3) to each query (M, 3) within max_radius through PhotonMap "
        "(integrators/photon_map.h): (indices int64 (M, k) into points, -1 padded; squared distances "
        "float64 (M, k), inf padded), nearest first; with_r2: also knn's r2 (M,) (tests).");
}
