// Render settings (integrators/settings.h): _core.IntegratorOptions, the typed options an
// Integrator (and the testing.render_* probes) is built from, and the user-facing schema
// _core.render_settings with the enums it names (_core.ToneMap, _core.SettingType).
#include "bindings/convert.h"

namespace rt::bind {

namespace {

// One setting of the schema as Python values (the enums' members by name).
struct SettingRecord {
    std::string name, doc, noun, flag;
    SettingType type;
    py::object default_value, defaults, minimum, maximum, choices, fields;
    bool minimum_exclusive;
};

py::object value_of(const SettingValue& v, py::object enum_type) {
    if (std::holds_alternative<int64_t>(v)) {
        int64_t x = std::get<int64_t>(v);
        return enum_type.is_none() ? py::object(py::int_(x)) : enum_type(x).attr("name");
    }
    if (std::holds_alternative<double>(v)) return py::float_(std::get<double>(v));
    if (std::holds_alternative<bool>(v)) return py::bool_(std::get<bool>(v));
    if (std::holds_alternative<std::array<Vec3, 2>>(v)) {
        const auto& g = std::get<std::array<Vec3, 2>>(v);
        return py::make_tuple(py::make_tuple(g[0].x, g[0].y, g[0].z), py::make_tuple(g[1].x, g[1].y, g[1].z));
    }
    if (std::holds_alternative<std::array<double, 2>>(v)) {
        const auto& t = std::get<std::array<double, 2>>(v);
        return py::make_tuple(t[0], t[1]);
    }
    if (std::holds_alternative<Vec3>(v)) {
        const Vec3& c = std::get<Vec3>(v);
        return py::make_tuple(c.x, c.y, c.z);
    }
    return py::none();
}

py::object optional_number(const std::optional<double>& x, SettingType type) {
    if (!x) return py::none();
    if (type == SettingType::Integer) return py::int_((int64_t)*x);
    return py::float_(*x);
}

py::dict records(py::module_& m, const std::vector<RenderSetting>& settings) {
    py::dict out;
    py::object kinds = m.attr("IntegratorKind");
    for (const RenderSetting& s : settings) {
        py::object enum_type = s.choices.empty() ? py::object(py::none()) : py::object(m.attr(s.choices.c_str()));
        py::dict defaults;
        for (int k = 0; k < kIntegratorKinds; ++k) defaults[kinds(k).attr("name")] = value_of(s.by[k], enum_type);
        SettingRecord r{
            s.name,
            s.doc,
            s.noun,
            s.flag,
            s.type,
            value_of(s.by[(int)IntegratorKind::Whitted], enum_type),
            defaults,
            optional_number(s.minimum, s.type),
            optional_number(s.maximum, s.type),
            enum_type.is_none() ? py::object(py::none()) : py::object(py::tuple(enum_type.attr("__members__"))),
            records(m, s.fields),
            s.minimum_exclusive};
        out[s.name.c_str()] = r;
    }
    return out;
}

template <class C>
void vec3_field(C& c, const char* name, Vec3 IntegratorOptions::*f, const char* doc) {
    c.def_property(
        name, [f](const BoundOptions& o) { return py::make_tuple((o.*f).x, (o.*f).y, (o.*f).z); },
        [f, name](BoundOptions& o, const std::vector<double>& v) { o.*f = vec3(v, name); }, doc);
}

}  // namespace

IntegratorSettings settings_of(IntegratorKind kind, const BoundOptions& o, const Scene& scene, const Camera& camera,
                               Held& held) {
    IntegratorInputs in;
    if (!o.environment.is_none()) {
        held.environment = o.environment.cast<Array<float>>();
        in.environment = environment_view(held.environment);
    }
    if (!o.environment_sampler.is_none()) {
        held.environment_sampler = o.environment_sampler.cast<const EnvironmentSampling&>().sampler;
        in.environment_sampler = held.environment_sampler.get();
    }
    if (!o.caustics.is_none()) in.caustics = o.caustics.cast<const CausticPhotons&>().map;
    if (!o.radiosity.is_none()) in.radiosity = o.radiosity.cast<const RadiosityHandle&>().solution;
    return integrator_settings(kind, o, scene, camera, in);
}

void bind_integrator_options(py::module_& m) {
    py::class_<BoundOptions> c(m, "IntegratorOptions",
                               "What an Integrator (and testing.render_whitted, render_path) is built from besides "
                               "the scene and camera (integrators/settings.h); keywords set fields by name");
    c.def(py::init([](py::kwargs kw) {
        BoundOptions o;
        py::object view = py::cast(&o, py::return_value_policy::reference);
        for (auto item : kw) py::setattr(view, item.first, item.second);  // an unknown name: AttributeError
        return o;
    }));
    vec3_field(c, "ambient", &IntegratorOptions::ambient, "Whitted's ambient light (linear RGB)");
    vec3_field(c, "background_top", &IntegratorOptions::background_top, "the gradient's top (without an environment)");
    vec3_field(c, "background_bottom", &IntegratorOptions::background_bottom, "... and its bottom");
    c.def_readwrite("max_depth", &BoundOptions::max_depth,
                    "whitted: mirror bounces; path: longest path in segments; None: the integrator's default "
                    "(render_settings['max_depth'].defaults)");
    c.def_readwrite("rr_depth", &BoundOptions::rr_depth, "path: Russian roulette from paths this long on");
    c.def_readwrite("threads", &BoundOptions::threads, "worker threads, 0: every core");
    c.def_readwrite("texture_filtering", &BoundOptions::texture_filtering,
                    "ray-cone texture filtering (False: point-sampled, the tests' and benchmarks' baseline)");
    c.def_readwrite("sampler", &BoundOptions::sampler, "a SamplerKind: the dimensions past the camera's");
    c.def_readwrite("seed", &BoundOptions::seed, "the sampler's seed");
    c.def_readwrite("photon_k", &BoundOptions::photon_k, "photon: nearest photons in each caustic estimate");
    c.def_readwrite("toon_bands", &BoundOptions::toon_bands,
                    "whitted: cel shading with this many diffuse levels (shading/phong.h toon); 0: Phong");
    c.def_readwrite("mlt_mutations_per_pixel", &BoundOptions::mlt_mutations_per_pixel, "mlt: mutations a pixel");
    c.def_readwrite("mlt_large_step", &BoundOptions::mlt_large_step, "mlt: the probability of a large step");
    c.def_readwrite("mlt_bootstrap", &BoundOptions::mlt_bootstrap, "mlt: samples of the bootstrap pass");
    c.def_readwrite("mlt_chains", &BoundOptions::mlt_chains, "mlt: Markov chains (0: the default)");
    c.def_readwrite("mlt_direct", &BoundOptions::mlt_direct,
                    "mlt: camera samples a pixel of what is seen directly, rendered apart from the chains (0: none)");
    c.def_readwrite("mlt_shutter", &BoundOptions::mlt_shutter, "mlt: the core's shutter (open, close)");
    c.def_readwrite("bdpt_s", &BoundOptions::bdpt_s, "bdpt: only the strategy of s light vertices (-1: every one)");
    c.def_readwrite("bdpt_t", &BoundOptions::bdpt_t, "bdpt: ... and t camera vertices");
    c.def_readwrite("bdpt_weighted", &BoundOptions::bdpt_weighted,
                    "bdpt: that strategy with its MIS weight (False: weight 1)");
    c.def_readwrite("environment", &BoundOptions::environment,
                    "an (H, W, 3) float32 lat-long image replacing the gradient, or None");
    c.def_readwrite("environment_sampler", &BoundOptions::environment_sampler,
                    "path, photon: the environment's EnvironmentSampling, or None (uniform directions)");
    c.def_readwrite("caustics", &BoundOptions::caustics, "photon: the render's CausticPhotons, or None");
    c.def_readwrite("radiosity", &BoundOptions::radiosity, "radiosity: the render's RadiositySolution, or None");
    c.def_readwrite("radiosity_gathers", &BoundOptions::radiosity_gathers,
                    "radiosity: light samples and gather rays a camera sample at a surface it gathers");
}

void bind_settings(py::module_& m) {
    bind_enum<ToneMap>(m, "ToneMap", "The PNG's tone curves (integrators/settings.h, raytracer/imageio/write.py)",
                       {{"clamp", ToneMap::Clamp}, {"srgb", ToneMap::Srgb}, {"filmic", ToneMap::Filmic}});
    bind_enum<SettingType>(m, "SettingType", "A render setting's value type (integrators/settings.h)",
                           {{"integer", SettingType::Integer},
                            {"number", SettingType::Number},
                            {"choice", SettingType::Choice},
                            {"background", SettingType::Background},
                            {"filter", SettingType::Filter},
                            {"table", SettingType::Table},
                            {"interval", SettingType::Interval},
                            {"boolean", SettingType::Boolean},
                            {"medium", SettingType::Medium},
                            {"colour", SettingType::Colour}});
    bind_enum<NprShading>(m, "NprShading", "The render option npr's shading (integrators/settings.h)",
                          {{"phong", NprShading::Phong}, {"toon", NprShading::Toon}});
    py::class_<SettingRecord>(m, "RenderSetting", "One user-facing render setting (integrators/settings.h)")
        .def_readonly("name", &SettingRecord::name)
        .def_readonly("type", &SettingRecord::type, "a SettingType")
        .def_readonly("doc", &SettingRecord::doc, "one line: what it sets")
        .def_readonly("default", &SettingRecord::default_value, "the default under 'whitted' (None: the scene's)")
        .def_readonly("defaults", &SettingRecord::defaults, "integrator name -> the default under it")
        .def_readonly("minimum", &SettingRecord::minimum, "the least value allowed, or None")
        .def_readonly("minimum_exclusive", &SettingRecord::minimum_exclusive, "True: above the minimum")
        .def_readonly("maximum", &SettingRecord::maximum, "the greatest value allowed, or None")
        .def_readonly("choices", &SettingRecord::choices, "choice, filter: the names it takes (a _core enum's)")
        .def_readonly("noun", &SettingRecord::noun, "what a value out of bounds should be, in messages")
        .def_readonly("flag", &SettingRecord::flag, "the rt flag and batch manifest field that set it ('' none)")
        .def_readonly("fields", &SettingRecord::fields, "table: its fields, name -> RenderSetting")
        .def("__repr__", [](const SettingRecord& r) { return "<RenderSetting " + r.name + ">"; });
    m.attr("render_settings") = records(m, render_settings());
}

}  // namespace rt::bind
