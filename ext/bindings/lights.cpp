// Lights: the point lights of a Scene, its area lights (the emissive primitives the core
// finds, lights/scene_lights.h), and the environment's importance sampling.
#include "bindings/convert.h"

namespace rt::bind {

namespace {

// A scene's area lights as Python sees them (Scene.area_lights): what the core found, for
// tests and reports; the integrators take them from the scene themselves.
struct AreaLightSet {
    std::shared_ptr<const std::vector<AreaLight>> lights;
};

template <class T, class Get>
Array<T> per_light(const AreaLightSet& a, Get get) {
    Array<T> out({(py::ssize_t)a.lights->size()});
    for (size_t i = 0; i < a.lights->size(); ++i) out.mutable_data()[i] = get((*a.lights)[i]);
    return out;
}

}  // namespace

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

    py::class_<AreaLightSet>(m, "AreaLights", "A scene's emissive primitives as lights (lights/scene_lights.h)")
        .def("__len__", [](const AreaLightSet& a) { return a.lights->size(); })
        .def_property_readonly(
            "kinds",
            [](const AreaLightSet& a) { return per_light<int32_t>(a, [](auto& l) { return (int32_t)l.shape; }); },
            "how each is sampled: the shape kind of a sphere, disc or rectangle, or mesh")
        .def_property_readonly(
            "materials",
            [](const AreaLightSet& a) { return per_light<int32_t>(a, [](auto& l) { return l.material; }); })
        .def_property_readonly(
            "solids", [](const AreaLightSet& a) { return per_light<int32_t>(a, [](auto& l) { return l.solid; }); },
            "each light's primitive as SurfaceHit::solid numbers them")
        .def_property_readonly(
            "matrices",
            [](const AreaLightSet& a) {
                Array<double> out({(py::ssize_t)a.lights->size(), (py::ssize_t)3, (py::ssize_t)4});
                for (size_t i = 0; i < a.lights->size(); ++i)
                    for (int r = 0; r < 3; ++r)
                        for (int c = 0; c < 4; ++c)
                            out.mutable_data()[12 * i + 4 * r + c] = (*a.lights)[i].world_from_object.m[r][c];
                return out;
            },
            "(N, 3, 4) world_from_object of each light's shape (a box's face for its rectangles)");
    scene.def_property_readonly(
        "area_lights", [](const Scene& s) { return AreaLightSet{s.area_lights()}; },
        "The emissive primitives the core samples as lights, found from the scene's primitives and materials");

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
