// The ray-tree recorder of rt explain (integrators/recorder.h): _core.Recorder, passed to
// _core.Integrator.render(..., recorder=...) for one pixel's batch, read back as lists of
// dicts (a few dozen records: nothing here is on a hot path).
#include "integrators/recorder.h"
#include "bindings/convert.h"

namespace rt::bind {

namespace {

py::tuple v3(const Vec3& v) { return py::make_tuple(v.x, v.y, v.z); }

py::dict ray_record(const RecordedRay& r) {
    py::dict d;
    d["parent"] = r.parent, d["sample"] = r.sample, d["depth"] = r.depth, d["kind"] = r.kind;
    d["origin"] = v3(r.o), d["direction"] = v3(r.d), d["time"] = r.time;
    d["throughput"] = v3(r.throughput), d["arriving"] = v3(r.arriving);
    d["hit"] = r.hit;
    if (r.hit) {
        d["t"] = r.t, d["solid"] = r.solid, d["material"] = r.material, d["front"] = r.front;
        d["geom_id"] = r.geom_id, d["prim_id"] = r.prim_id;
        d["inst_id"] = r.inst_id == RTC_INVALID_GEOMETRY_ID ? -1 : (int64_t)r.inst_id;
        d["point"] = v3(r.p), d["geometric_normal"] = v3(r.ng), d["normal"] = v3(r.ns), d["kd"] = v3(r.kd);
    }
    d["bsdf_weight"] = v3(r.bsdf_weight), d["pdf"] = r.pdf, d["roulette"] = r.roulette;
    d["delta"] = r.delta, d["transmitted"] = r.transmitted, d["branch"] = r.branch;
    d["scattered"] = r.scattered;
    if (r.scattered) d["t"] = r.t, d["point"] = v3(r.p);
    return d;
}

py::dict shadow_record(const RecordedShadow& s) {
    py::dict d;
    d["ray"] = s.ray, d["light_kind"] = s.light_kind, d["light"] = s.light;
    d["origin"] = v3(s.o), d["direction"] = v3(s.d), d["tmax"] = s.tmax, d["blocked"] = s.blocked;
    d["behind"] = s.behind, d["medium_t"] = s.medium_t;
    d["blocker"] = s.blocker, d["blocker_material"] = s.blocker_material, d["blocker_t"] = s.blocker_t;
    d["transmittance"] = v3(s.transmittance), d["contribution"] = v3(s.contribution);
    d["light_pdf"] = s.light_pdf, d["bsdf_pdf"] = s.bsdf_pdf, d["weight"] = s.weight;
    return d;
}

py::dict term_record(const RecordedTerm& t) {
    py::dict d;
    d["ray"] = t.ray, d["shadow"] = t.shadow, d["sample"] = t.sample, d["kind"] = t.kind;
    d["value"] = v3(t.value), d["weight"] = t.weight;
    return d;
}

template <class T, class F>
py::list records(const std::vector<T>& v, F f) {
    py::list out;
    for (const T& x : v) out.append(f(x));
    return out;
}

}  // namespace

void bind_recorder(py::module_& m) {
    bind_enum<RayKind>(m, "RayKind", "What made a recorded ray (integrators/recorder.h)",
                       {{"camera", RayKind::Camera},
                        {"reflected", RayKind::Reflected},
                        {"refracted", RayKind::Refracted},
                        {"bounce", RayKind::Bounce}});
    bind_enum<TermKind>(m, "TermKind", "What a recorded term is (integrators/recorder.h)",
                        {{"ambient", TermKind::Ambient},
                         {"emission", TermKind::Emission},
                         {"diffuse", TermKind::Diffuse},
                         {"specular", TermKind::Specular},
                         {"background", TermKind::Background},
                         {"light_sample", TermKind::LightSample},
                         {"caustic", TermKind::Caustic},
                         {"volume", TermKind::Volume},
                         {"scattered", TermKind::Scattered}});
    bind_enum<LightKind>(
        m, "LightKind", "The light a recorded shadow ray goes to (integrators/recorder.h)",
        {{"point", LightKind::Point}, {"area", LightKind::Area}, {"background", LightKind::Background}});
    py::class_<Recorder>(m, "Recorder",
                         "The ray tree of a batch, recorded by the integrator as it traces it "
                         "(Integrator.render(..., recorder=r); integrators/recorder.h)")
        .def(py::init<>())
        .def_property_readonly(
            "rays", [](const Recorder& r) { return records(r.rays, ray_record); },
            "every ray: parent (-1: a camera ray), sample, depth, kind (RayKind), origin, direction, throughput, "
            "arriving (absorption included), hit, and at a hit t, solid, material, point, normals, kd; a path "
            "bounce's bsdf_weight, pdf, roulette, delta, transmitted")
        .def_property_readonly(
            "shadows", [](const Recorder& r) { return records(r.shadows, shadow_record); },
            "every shadow ray: the ray whose hit queued it, light_kind (LightKind), light, origin, direction, tmax, "
            "blocked, the first surface along it (blocker: a solid, or -1), transmittance; a path's light sample "
            "contribution, light_pdf, bsdf_pdf, weight")
        .def_property_readonly(
            "terms", [](const Recorder& r) { return records(r.terms, term_record); },
            "every term added to a sample: ray, shadow (-1: none), sample, kind (TermKind), value, weight (MIS)")
        .def_property_readonly(
            "radiance",
            [](const Recorder& r) {
                py::array_t<double> a({(py::ssize_t)r.radiance.size(), (py::ssize_t)3});
                auto o = a.mutable_unchecked<2>();
                for (size_t i = 0; i < r.radiance.size(); ++i)
                    o(i, 0) = r.radiance[i].x, o(i, 1) = r.radiance[i].y, o(i, 2) = r.radiance[i].z;
                return a;
            },
            "(N, 3) float64: each sample's radiance as the integrator left it (before the film's float32)")
        .def_property_readonly(
            "film",
            [](const Recorder& r) {
                py::array_t<float> a({(py::ssize_t)(r.film.size() / 2), (py::ssize_t)2});
                std::copy(r.film.begin(), r.film.end(), a.mutable_data());
                return a;
            },
            "(N, 2) float32: each sample's film x, y (pixels)");
}

}  // namespace rt::bind
