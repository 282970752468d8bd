#include "integrators/recorder.h"

#include "scene.h"

namespace rt {

void Recorder::at(size_t i, const Vec3& tp, const Hit& h, const SurfaceHit* s, const Vec3* kd, const Vec3* ns) {
    at_shadow = -1;
    at_ray = i < current.size() ? current[i] : -1;
    if (at_ray < 0) return;
    RecordedRay& x = rays[at_ray];
    x.arriving = tp;
    x.hit = s != nullptr;
    if (!s) return;
    x.t = h.t, x.geom_id = h.geom_id, x.prim_id = h.prim_id, x.inst_id = h.inst_id;
    x.solid = s->solid, x.material = s->material, x.front = s->front;
    x.p = s->p, x.ng = s->ng, x.ns = *ns, x.kd = *kd;
}

void Recorder::shadow_results(const Scene& scene, const Ray* r, size_t n, const char* blocked,
                              const Vec3* transmittance) {
    for (size_t k = 0; k < n && k < queued_shadows.size(); ++k) {
        RecordedShadow& x = shadows[queued_shadows[k]];
        x.o = r[k].o, x.d = r[k].d, x.tmax = r[k].tmax;
        x.blocked = blocked[k] != 0;
        if (transmittance) x.transmittance = transmittance[k];
        // The first surface along the shadow ray: one more ray, traced only when recording.
        Hit h;
        intersect_stream(scene.handle(), &r[k], 1, &h, false);
        if (h.hit() && h.t <= r[k].tmax) {
            SurfaceHit s = scene.surface(r[k], h, false);
            x.blocker = s.solid, x.blocker_material = s.material, x.blocker_t = h.t;
        }
    }
}

void Recorder::finish(const Vec3* L, const float* film_xy, int stride, size_t n) {
    for (size_t i = 0; i < n; ++i) {
        radiance.push_back(L[i]);
        film.push_back(film_xy[stride * i]);
        film.push_back(film_xy[stride * i + 1]);
    }
}

void Recorder::term(TermKind kind, const Vec3& value, double weight) {
    RecordedTerm& x = terms.emplace_back();
    x.ray = at_ray, x.shadow = at_shadow, x.kind = kind, x.value = value, x.weight = weight;
    if (at_ray >= 0) x.sample = rays[at_ray].sample;
    if (at_shadow >= 0 && x.ray < 0) x.ray = shadows[at_shadow].ray, x.sample = rays[x.ray].sample;
}

RecordedShadow& Recorder::shadow(LightKind kind, int32_t light) {
    queued_shadows.push_back((int32_t)shadows.size());
    RecordedShadow& x = shadows.emplace_back();
    x.ray = at_ray, x.light_kind = kind, x.light = light;
    return x;
}

void Recorder::behind(LightKind kind, int32_t light, const Vec3& dir) {
    RecordedShadow& x = shadows.emplace_back();
    x.ray = at_ray, x.light_kind = kind, x.light = light, x.d = dir, x.behind = true;
}

RecordedRay& Recorder::spawn(RayKind kind) {
    next.push_back((int32_t)rays.size());
    RecordedRay& x = rays.emplace_back();
    x.parent = at_ray, x.kind = kind;
    if (at_ray >= 0) x.sample = rays[at_ray].sample;
    return x;
}

}  // namespace rt
