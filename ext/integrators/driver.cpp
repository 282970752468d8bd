#include "integrators/driver.h"

#include <algorithm>

#include "media/volume.h"

namespace rt {

void fill_chunk_samples(const SampleBatch& b, size_t begin, size_t n, float* film, uint32_t* ids) {
    if (b.generate) {
        camera_samples_range(*b.generate, begin, begin + n, film, ids);
        // In float32, as numpy does it (samplers.shutter_time), so that both agree.
        const float open = (float)b.shutter_open, length = (float)(b.shutter_close - b.shutter_open);
        for (size_t i = 0; i < n; ++i) {
            float& t = film[5 * i + 4];
            if (b.shutter_close == b.shutter_open) {
                t = open;
            } else {
                t *= length;
                t += open;
            }
        }
        return;
    }
    for (size_t i = 0; i < n; ++i) {
        const size_t g = begin + i;
        const float* f = b.film + (size_t)b.stride * g;
        float* o = film + 5 * i;
        o[0] = f[0], o[1] = f[1];
        o[2] = b.stride >= 4 ? f[2] : 0.5f;
        o[3] = b.stride >= 4 ? f[3] : 0.5f;
        o[4] = b.stride >= 5 ? f[4] : 0.0f;
        ids[2 * i] = b.ids ? b.ids[2 * g] : (uint32_t)g;
        ids[2 * i + 1] = b.ids ? b.ids[2 * g + 1] : 0;
    }
}

// Shadow rays where the scene has transparent solids: each is traced surface by surface.
// A transparent surface lets the light through, tinted by its transmit colour (and, on
// leaving a solid, by its absorption along the stretch inside); an opaque one blocks it.
// Light is not bent on the way (no caustics) and Fresnel loss is not counted.
constexpr int kMaxShadowCrossings = 8;

namespace {
// Every shadow ray starts unblocked, at full transmittance, as the first round's stream.
void start_crossings(const Ray* shadow_rays, size_t ns, char* blocked, ShadowCrossings& x) {
    x.rays.reset(ns);
    x.index.reset(ns);
    if (x.transmittance.size() < ns) x.transmittance.resize(ns);
    for (size_t k = 0; k < ns; ++k) {
        blocked[k] = 0;
        x.transmittance[k] = {1, 1, 1};
        x.rays.push() = shadow_rays[k];
        x.index.push() = (uint32_t)k;
    }
}
}  // namespace

void trace_transparent_shadows(const Scene& scene, const Ray* shadow_rays, size_t ns, char* blocked, ShadowCrossings& x,
                               RayCounts& counts) {
    RTCScene rtc = scene.handle();
    start_crossings(shadow_rays, ns, blocked, x);
    for (int round = 0; round < kMaxShadowCrossings && x.rays.size; ++round) {
        size_t m = x.rays.size;
        if (x.hits.size() < m) x.hits.resize(m);
        intersect_stream(rtc, x.rays.data(), m, x.hits.data(), false);
        if (round > 0) counts.shadow += m;
        size_t kept = 0;
        for (size_t i = 0; i < m; ++i) {
            const Ray& r = x.rays[i];
            const Hit& h = x.hits[i];
            uint32_t k = x.index[i];
            if (!h.hit()) continue;  // reached the light
            SurfaceHit s = scene.surface(r, h);
            const Material& mat = scene.materials[s.material];
            Vec3& t = x.transmittance[k];
            if (!mat.transparent()) {
                blocked[k] = 1;
                continue;
            }
            t *= mat.transmit;
            if (!s.front) t *= beer_lambert(mat.absorption, h.t);
            if (max_component(t) <= 0) {
                blocked[k] = 1;
                continue;
            }
            double eps = surface_epsilon(s.p, h.t);
            Vec3 o = s.p + r.d * eps;
            double left = r.tmax - h.t - eps;
            if (!(left > 0)) continue;
            x.rays[kept] = {o, r.d, left, r.time};
            x.index[kept] = k;
            ++kept;
        }
        x.rays.size = kept;
        x.index.size = kept;
    }
    for (size_t i = 0; i < x.rays.size; ++i) blocked[x.index[i]] = 1;  // too many crossings
}

// Index-matched boundaries a shadow ray may cross (a medium inside a solid inside fog and
// back out is four); beyond, it counts as blocked.
constexpr int kMaxMediumCrossings = 16;

void trace_medium_shadows(const Scene& scene, const Ray* shadow_rays, const MediumStack* media, size_t ns,
                          char* blocked, ShadowCrossings& x, RayCounts& counts, bool transparent, bool stochastic) {
    RTCScene rtc = scene.handle();
    start_crossings(shadow_rays, ns, blocked, x);
    if (x.media.size() < ns) x.media.resize(ns);
    std::copy(media, media + ns, x.media.begin());
    for (int round = 0; round < kMaxMediumCrossings && x.rays.size; ++round) {
        size_t m = x.rays.size;
        if (x.hits.size() < m) x.hits.resize(m);
        intersect_stream(rtc, x.rays.data(), m, x.hits.data(), false);
        if (round > 0) counts.shadow += m;
        size_t kept = 0;
        for (size_t i = 0; i < m; ++i) {
            const Ray& r = x.rays[i];
            const Hit& h = x.hits[i];
            uint32_t k = x.index[i];
            MediumStack& inside = x.media[k];
            Vec3& t = x.transmittance[k];
            // The stretch to the next surface (or to the light) inside the current medium.
            const double stretch = h.hit() ? (double)h.t : (double)r.tmax;
            const int32_t top = inside.top();
            if (top >= 0) t *= beer_lambert(scene.materials[top].absorption, stretch);
            if (const Medium* med = scene.medium_in(top)) {
                TrackRng rng(ray_seed(r.o, r.d, (uint32_t)round));
                t *= medium_transmittance(scene, *med, inside.top_solid(), r, stretch, stochastic ? &rng : nullptr);
            }
            if (!h.hit()) continue;  // reached the light
            SurfaceHit s = scene.surface(r, h, false);
            const Material& mat = scene.materials[s.material];
            const bool passes = mat.null_boundary() || (transparent && mat.transparent());
            if (passes && !mat.null_boundary()) t *= mat.transmit;
            if (!passes || !(max_component(t) > 0)) {
                blocked[k] = 1;
                continue;
            }
            if (s.front)
                inside.push(s.solid, s.material);
            else
                inside.leave(s.solid);
            double eps = surface_epsilon(s.p, h.t);
            double left = r.tmax - h.t - eps;
            if (!(left > 0)) continue;
            x.rays[kept] = {s.p + r.d * eps, r.d, left, r.time};
            x.index[kept] = k;
            ++kept;
        }
        x.rays.size = kept;
        x.index.size = kept;
    }
    for (size_t i = 0; i < x.rays.size; ++i) blocked[x.index[i]] = 1;  // too many crossings
}

namespace {
struct VolumeSpan {
    double t0, t1;
    uint32_t prim;
    Vec3 o, d;  // the ray in the volume's model frame
};
}  // namespace

void volume_along(const Scene& scene, const Ray& r, double t_end, bool emission, Vec3& C, double& T) {
    thread_local std::vector<VolumeSpan> spans;
    spans.clear();
    const AnalyticSet& set = scene.analytic();
    for (uint32_t p : scene.volumes()) {
        const PrimFrame f = frame_at(set, set.prims[p], r.time);
        VolumeSpan v;
        v.o = f.object_from_world.point(r.o), v.d = f.object_from_world.vector(r.d), v.prim = p;
        if (volume_span(v.o, v.d, 0.0, t_end, v.t0, v.t1)) spans.push_back(v);
    }
    if (spans.size() > 1)
        std::sort(spans.begin(), spans.end(), [](const VolumeSpan& a, const VolumeSpan& b) {
            return a.t0 != b.t0 ? a.t0 < b.t0 : a.prim < b.prim;
        });
    for (const VolumeSpan& v : spans) {
        if (!(T > 0)) break;
        volume_integrate(volume_data(set.params_of(set.prims[v.prim])), v.o, v.d, v.t0, v.t1, emission, C, T);
    }
}

const Vec3* volume_shadows(const Scene& scene, const Ray* shadow_rays, size_t ns, const char* blocked,
                           const Vec3* transmittance, std::vector<Vec3>& out) {
    if (out.size() < ns) out.resize(ns);
    for (size_t k = 0; k < ns; ++k) {
        out[k] = transmittance ? transmittance[k] : Vec3(1, 1, 1);
        if (blocked[k]) continue;
        Vec3 c{0, 0, 0};
        double t = 1;
        volume_along(scene, shadow_rays[k], shadow_rays[k].tmax, false, c, t);
        out[k] = out[k] * t;
    }
    return out.data();
}

}  // namespace rt
