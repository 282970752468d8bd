// Lights: the point lights of a Scene, area lights (emissive primitives), and the
// environment's importance sampling.
#include "bindings/convert.h"

namespace rt::bind {

namespace {

// The emissive primitives Python found (raytracer/driver.py area_light_rows): rows of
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

}  // namespace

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

void bind_lights(py::module_& m) {
    auto scene = py::reinterpret_borrow<py::class_<Scene>>(m.attr("Scene"));
    scene.def("set_lights", [](Scene& s, const Array<double>& rows) {
        if (rows.ndim() != 2 || (rows.shape(1) != PointLight::kFields && rows.shape(1) != PointLight::kFields + 2))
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
    });

    py::class_<AreaLightSet>(m, "AreaLights",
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
        m, "EnvironmentSampling", "An environment image's importance sampling for the path tracer, built once a render")
        .def(py::init([](const Array<float>& env) {
                 EnvironmentSampling e{env};
                 Environment view = environment_view(e.image);
                 py::gil_scoped_release nogil;
                 e.sampler->build(view);
                 return e;
             }),
             py::arg("environment"));
}

}  // namespace rt::bind
