// _core.RadiositySolution: a scene's radiosity solution (integrators/radiosity_solve.h),
// solved once a render (GIL released), saved to a file and loaded back for other views.
#include "bindings/convert.h"

#include <stdexcept>

namespace rt::bind {

namespace {

RadiosityParams params_of(double patch_size, double tolerance, int64_t max_patches, uint32_t seed, int threads,
                          std::pair<double, double> shutter) {
    if (!(patch_size >= 0)) throw py::value_error("patch_size must be >= 0 (0: the default)");
    if (!(tolerance > 0 && tolerance <= 1)) throw py::value_error("tolerance must be in (0, 1]");
    if (max_patches < 1) throw py::value_error("max_patches must be >= 1");
    RadiosityParams p;
    p.patch_size = patch_size, p.tolerance = tolerance, p.max_patches = max_patches, p.seed = seed, p.threads = threads;
    p.shutter_open = shutter.first, p.shutter_close = shutter.second;
    return p;
}

}  // namespace

void bind_radiosity(py::module_& m) {
    py::class_<RadiosityHandle>(m, "RadiositySolution",
                                "A scene's radiosity solution (integrators/radiosity_solve.h): the patch mesh and "
                                "the irradiance at its vertices, view-independent")
        .def(py::init([](Scene& scene, double patch_size, double tolerance, int64_t max_patches, uint32_t seed,
                         int threads, std::pair<double, double> shutter) {
                 RadiosityParams p = params_of(patch_size, tolerance, max_patches, seed, threads, shutter);
                 py::gil_scoped_release nogil;
                 scene.commit();
                 return RadiosityHandle{solve_radiosity(scene, p)};
             }),
             py::arg("scene"), py::arg("patch_size") = 0.0, py::arg("tolerance") = 0.001,
             py::arg("max_patches") = 10000, py::arg("seed") = 0, py::arg("threads") = 0,
             py::arg("shutter") = std::make_pair(0.0, 0.0),
             "Meshes and solves the scene (patch_size 0: the scene's diagonal / 12; shutter: the rays' times, "
             "raytracer.driver.core_shutter)")
        .def_static(
            "load",
            [](const std::string& path, Scene& scene, double patch_size, double tolerance, int64_t max_patches,
               uint32_t seed, int threads, std::pair<double, double> shutter) -> py::object {
                RadiosityParams p = params_of(patch_size, tolerance, max_patches, seed, threads, shutter);
                std::shared_ptr<RadiositySolution> sol;
                try {
                    py::gil_scoped_release nogil;
                    scene.commit();
                    sol = load_radiosity(scene, p, path);
                } catch (const std::runtime_error& e) {
                    throw py::value_error(e.what());
                }
                if (!sol) return py::none();
                return py::cast(RadiosityHandle{sol});
            },
            py::arg("path"), py::arg("scene"), py::arg("patch_size") = 0.0, py::arg("tolerance") = 0.001,
            py::arg("max_patches") = 10000, py::arg("seed") = 0, py::arg("threads") = 0,
            py::arg("shutter") = std::make_pair(0.0, 0.0),
            "The solution saved in `path` if it was solved for this scene with these settings, else None")
        .def(
            "save",
            [](const RadiosityHandle& h, const std::string& path) {
                try {
                    save_radiosity(*h.solution, path);
                } catch (const std::runtime_error& e) {
                    throw py::value_error(e.what());
                }
            },
            py::arg("path"))
        .def_property_readonly("patches", [](const RadiosityHandle& h) { return h.solution->stats.patches; })
        .def_property_readonly("elements", [](const RadiosityHandle& h) { return h.solution->stats.elements; })
        .def_property_readonly(
            "clusters",
            [](const RadiosityHandle& h) {
                size_t n = 0;
                for (const RadFace& f : h.solution->mesh.faces) n += f.kind == RadFaceKind::Cluster;
                return n;
            },
            "the patches that are clusters of a fine mesh's or a Bezier patch's triangles (each side counted)")
        .def_property_readonly("vertices", [](const RadiosityHandle& h) { return h.solution->stats.vertices; })
        .def_property_readonly("shots", [](const RadiosityHandle& h) { return h.solution->stats.shots; })
        .def_property_readonly("rays", [](const RadiosityHandle& h) { return h.solution->stats.rays; })
        .def_property_readonly(
            "unshot", [](const RadiosityHandle& h) { return h.solution->stats.unshot; },
            "the unshot power left over the power emitted")
        .def_property_readonly(
            "emitted", [](const RadiosityHandle& h) { return h.solution->stats.emitted; },
            "the lights' power: sum over RGB of area x radiance (a point light 4 pi colour)")
        .def_property_readonly("converged", [](const RadiosityHandle& h) { return h.solution->stats.converged; })
        .def_property_readonly("patch_size", [](const RadiosityHandle& h) { return h.solution->stats.patch_size; })
        .def_property_readonly(
            "skipped",
            [](const RadiosityHandle& h) {
                py::dict d;
                for (const auto& [name, n] : h.solution->mesh.skipped) d[name.c_str()] = n;
                return d;
            },
            "surfaces it does not mesh, counted by kind name: a shape's, 'primitive in motion' or "
            "'surface beyond max_patches' (past the patch budget)")
        .def(
            "element_table",
            [](const RadiosityHandle& h) {
                const RadiosityMesh& mesh = h.solution->mesh;
                std::vector<uint32_t> leaves = mesh.leaves();
                const py::ssize_t n = (py::ssize_t)leaves.size();
                py::array_t<int32_t> solid(n), face(n);
                py::array_t<bool> back(n);
                py::array_t<double> area(n), centre({n, (py::ssize_t)3}), E({n, (py::ssize_t)3});
                auto sd = solid.mutable_unchecked<1>();
                auto fd = face.mutable_unchecked<1>();
                auto bd = back.mutable_unchecked<1>();
                auto ad = area.mutable_unchecked<1>();
                auto cd = centre.mutable_unchecked<2>();
                auto ed = E.mutable_unchecked<2>();
                for (py::ssize_t k = 0; k < n; ++k) {
                    const RadNode& nd = mesh.nodes[leaves[k]];
                    const RadFace& f = mesh.faces[nd.face];
                    sd(k) = f.solid, fd(k) = (int32_t)nd.face, bd(k) = f.back, ad(k) = nd.area;
                    Vec3 c = mesh.point(f, (nd.i0 + 0.5 * nd.size) / f.width(), (nd.j0 + 0.5 * nd.size) / f.height());
                    Vec3 e(0, 0, 0);
                    for (int j = 0; j < 4; ++j) e += mesh.vertices[nd.v[j]].E * 0.25;
                    cd(k, 0) = c.x, cd(k, 1) = c.y, cd(k, 2) = c.z;
                    ed(k, 0) = e.x, ed(k, 1) = e.y, ed(k, 2) = e.z;
                }
                py::dict d;
                d["solid"] = solid, d["face"] = face, d["back"] = back, d["area"] = area;
                d["centre"] = centre, d["irradiance"] = E;
                return d;
            },
            "every element: solid (Scene::surface's), face, back (the back side of a flat surface), area, "
            "centre (N, 3) and irradiance (N, 3): the mean of its corners'");
}

}  // namespace rt::bind
