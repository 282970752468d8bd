// Lights: the point lights of a Scene, its area lights (the emissive primitives the core
// finds, lights/scene_lights.h), and the environment's importance sampling.
#include "bindings/records.h"

namespace rt::bind {

namespace {

// A scene's area lights as Python sees them (Scene.area_lights): what the core found, for
// tests and reports; the integrators take them from the scene themselves.
struct AreaLightSet {
    std::shared_ptr<const std::vector<AreaLight>> lights;
};

const Fields<PointLight>& point_light_fields() {
    static const Fields<PointLight> f = {
        {"position", &PointLight::position, "where it is (the centre of a spherical light)"},
        {"colour", &PointLight::colour, "intensity, linear RGB"},
        {"falloff", &PointLight::falloff, "c0, c1, c2 of the falloff colour / (c0 + c1 d + c2 d^2)"},
        {"radius", &PointLight::radius, "> 0: a spherical light with soft shadows"},
        {"samples", &PointLight::samples, "shadow rays per lit point for a spherical light"},
    };
    return f;
}

template <class T, class Get>
Array<T> per_light(const AreaLightSet& a, Get get) {
    Array<T> out({(py::ssize_t)a.lights->size()});
    for (size_t i = 0; i < a.lights->size(); ++i) out.mutable_data()[i] = get((*a.lights)[i]);
    return out;
}

}  // namespace

void bind_lights(py::module_& m) {
    py::class_<PointLight> light(m, "PointLight", "A point or spherical light (shading/material.h)");
    def_fields(light, point_light_fields(), [](PointLight&, const std::string&, py::handle) { return false; });
    auto scene = py::reinterpret_borrow<py::class_<Scene>>(m.attr("Scene"));
    scene.def(
        "set_lights",
        [](Scene& s, py::handle records) {
            s.lights = records_from(records, point_light_fields());
            for (PointLight& l : s.lights) l.samples = std::max(1, l.samples);
        },
        py::arg("lights"), "The point lights: a list of PointLight or an array of PointLight.dtype");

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
