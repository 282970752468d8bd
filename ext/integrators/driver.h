// The one wavefront loop every integrator runs (pbrt-v4's RayIntegrator idea, in streams):
// work is cut into chunks, dealt to worker threads (parallel.h); a chunk's rays go to
// Embree as one stream a bounce (packets of 16, tracing.h), and the shadow rays its hits
// ask for as a second stream, through rtcOccluded16 or surface by surface past
// transparent solids. The driver owns the chunks, workers, streams, shadow passes, the
// absorption along each ray, the surface record with its texture and bump, the camera's
// samples and rays, the primary-hit AOVs and the ray counts. An integrator (a kernel)
// supplies only what happens where a ray ends: at a hit and at a miss, and what an
// unblocked shadow ray adds.
//
// Each ray carries its throughput, so what a path finds is added straight into its
// sample: "colour = local + throughput * colour(next ray)" is linear. A chunk's result
// depends only on its own samples, so the image is the same at any thread count.
//
// A kernel K is a struct the driver calls through templates (every call inlines; the hot
// loop is as fast as when each integrator wrote it out):
//   static constexpr size_t kChunk;        work items of kChunk samples (or photons)
//   static constexpr bool kCamera;         true: the driver makes camera rays and radiance
//   static constexpr bool kCoherentPrimary the first bounce's rays start together
//   State, Shadow, Scratch                 a ray's state (fields throughput, media,
//                                          cone_width, sample), a shadow ray's payload,
//                                          a worker's own storage
//   double spread; bool transparent_shadows;
//   size_t next_capacity(m, depth), shadow_capacity(m)   rays a bounce of m may queue
//   kCamera: void primary(Lane&, State&, const Ray&, uint32_t sample)  a camera ray's state
//   otherwise: void start(Lane&)           queues the chunk's first rays
//   void bounce(Lane&, size_t m, int depth)                before a bounce is shaded
//   void miss(Lane&, const Ray&, const State&, const Vec3& tp, int depth)
//   void hit(Lane&, const Vertex<State>&)
//   void unblocked(Lane&, size_t k, const Vec3* transmittance)  shadow ray k got through
//   void finish(Lane&)                     the chunk is traced
// and optionally (RaysPerItem below): kRaysPerItem, the rays a camera kernel's primary()
// queues a camera sample (BDPT: the camera ray and its light subpath's first ray), with
// bool camera_ray(const State&) naming the camera rays, whose first hits fill the AOVs.
//
// Media (media/medium.h): a ray inside a solid whose material has a medium, or outside
// every solid in a scene with fog, travels through that medium. A kernel with
// kSamplesMedia = true (the path tracer) is asked about it before the ray's hit or miss:
//   bool medium(Lane&, const Ray&, const Hit&, const State&, const Medium&, Vec3& tp, size_t i)
// true: the ray ended in the medium (the kernel scattered or ended it there); false: it
// reaches its hit or miss with tp weighted by the kernel's transmittance estimate. In a
// volumetric scene (Scene::volumetric) such a kernel's shadow rays carry the media stack
// they start in (Lane::shadow_ray's third argument) and pass through index-matched
// boundaries, dimmed by the media along them (trace_medium_shadows). Any other kernel has
// its rays absorbed by the medium's extinction (Beer-Lambert; a density grid's optical depth
// marched, media/tracking.h).
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <type_traits>
#include <vector>

#include "cameras/camera.h"
#include "integrators/common.h"
#include "integrators/recorder.h"
#include "media/tracking.h"
#include "parallel.h"
#include "scene.h"
#include "tracing.h"

namespace rt {

template <class K, class = void>
struct RaysPerItem : std::integral_constant<size_t, 1> {};
template <class K>
struct RaysPerItem<K, std::void_t<decltype(K::kRaysPerItem)>> : std::integral_constant<size_t, K::kRaysPerItem> {};
template <class K, class = void>
struct SamplesMedia : std::false_type {};
template <class K>
struct SamplesMedia<K, std::void_t<decltype(K::kSamplesMedia)>> : std::bool_constant<K::kSamplesMedia> {};
// A kernel with kDeterministicMedia = true (Whitted) has its shadow rays' density grids
// marched, not ratio-tracked.
template <class K, class = void>
struct DeterministicMedia : std::false_type {};
template <class K>
struct DeterministicMedia<K, std::void_t<decltype(K::kDeterministicMedia)>>
    : std::bool_constant<K::kDeterministicMedia> {};
template <class K, class State>
bool camera_ray(const K& kernel, const State& st) {
    if constexpr (RaysPerItem<K>::value > 1) return kernel.camera_ray(st);
    return true;
}

// A chunk's camera samples beside its rays: film x, y, lens u, v, time, and (pixel,
// sample index), which with the seed name the sample's further dimensions.
template <size_t N>
struct CameraChunk {
    float film[5 * N];
    uint32_t ids[2 * N];
    Vec3 L[N];    // each sample's radiance
    Vec3 dir[N];  // a pinhole camera's ray directions (Camera::directions)
    uint32_t pixel(size_t i) const { return ids[2 * i]; }
    uint32_t index(size_t i) const { return ids[2 * i + 1]; }
};
struct NoCamera {};

// Samples [begin, begin + n) of the batch into the chunk's arrays: copied (the lens centre
// and time 0 where the batch has film positions only), or made (SampleBatch::generate).
void fill_chunk_samples(const SampleBatch& b, size_t begin, size_t n, float* film, uint32_t* ids);

// Shadow rays past transparent solids, traced surface by surface (driver.cpp).
struct ShadowCrossings {
    Stream<Ray> rays;        // shadow rays continuing past transparent surfaces
    Stream<uint32_t> index;  // ... and the shadow ray each continues
    std::vector<Hit> hits;
    std::vector<Vec3> transmittance;  // through the transparent surfaces each crossed
    std::vector<MediumStack> media;   // trace_medium_shadows: the media each is inside
};
void trace_transparent_shadows(const Scene& scene, const Ray* shadow_rays, size_t ns, char* blocked, ShadowCrossings& x,
                               RayCounts& counts);
// Shadow rays in a volumetric scene, traced surface by surface from the media stacks they
// start in: an index-matched boundary lets the light through (entering or leaving its
// medium), anything else blocks it; the transmittance is the media's along the way.
// transparent: a transparent surface lets the light through too, tinted by its transmit
// colour (trace_transparent_shadows' reading, Whitted's). A density grid's transmittance is
// ratio tracking's (stochastic) or the marched optical depth's (deterministic).
void trace_medium_shadows(const Scene& scene, const Ray* shadow_rays, const MediumStack* media, size_t ns,
                          char* blocked, ShadowCrossings& x, RayCounts& counts, bool transparent = false,
                          bool stochastic = true);

// The transmittance of medium m filling solid `solid` along r over [0, t]: Beer-Lambert's
// closed form for a homogeneous medium; for a density grid, ratio tracking with rng, or
// the marched optical depth's without (rng null).
inline Vec3 medium_transmittance(const Scene& scene, const Medium& m, int32_t solid, const Ray& r, double t,
                                 TrackRng* rng) {
    PlacedGrid g;
    if (!scene.placed_grid(m, solid, g)) return transmittance(m.sigma_t(), t);
    if (rng) return ratio_track(m, g, r.o, r.d, 0.0, t, *rng);
    return transmittance(m.sigma_t(), march_optical(g, r.o, r.d, 0.0, t));
}

// Direct volume rendering (gr.volume, media/volume.h): every volume along ray r up to
// t_end, front to back (volumes whose cubes overlap one after the other, by where the ray
// enters them), composited behind what C and T hold: C gains the light they send back along
// the ray (with emission), T is multiplied by what they let through.
void volume_along(const Scene& scene, const Ray& r, double t_end, bool emission, Vec3& C, double& T);
// Each unblocked shadow ray's transmittance times the volumes' along it (into out).
const Vec3* volume_shadows(const Scene& scene, const Ray* shadow_rays, size_t ns, const char* blocked,
                           const Vec3* transmittance, std::vector<Vec3>& out);

// One worker's streams, reused from chunk to chunk. Cache-line aligned so that
// neighbouring workers never share a line.
template <class K>
struct alignas(64) Lane {
    using State = typename K::State;
    using Shadow = typename K::Shadow;
    size_t chunk = 0, begin = 0, n = 0;  // the chunk being traced: items [begin, begin + n)
    Stream<Ray> rays, next_rays, shadow_rays;
    Stream<State> state, next_state;
    Stream<Shadow> shadow;
    Stream<MediumStack> shadow_media;  // with media_shadows: the stack each shadow ray starts in
    bool media_shadows = false;
    std::vector<Hit> hits;
    std::vector<char> blocked;
    ShadowCrossings crossings;
    std::vector<Vec3> volume_tr;  // shadow rays' transmittance through volumes (volume_shadows)
    RayCounts counts;
    std::conditional_t<K::kCamera, CameraChunk<K::kChunk>, NoCamera> cam;
    typename K::Scratch scratch;
    Recorder* rec = nullptr;  // recording this chunk's rays (rt explain), or null: a render
    // A shadow ray for this bounce's shadow pass (written in place: set_ray).
    void shadow_ray(const Vec3& o, const Vec3& d, double tmax, float time, const Shadow& q) {
        set_ray(shadow_rays.push(), o, d, tmax, time);
        shadow.push() = q;
    }
    void shadow_ray(const Vec3& o, const Vec3& d, double tmax, float time, const Shadow& q, const MediumStack& media) {
        shadow_ray(o, d, tmax, time, q);
        if (media_shadows) shadow_media.push() = media;
    }
};

// What the driver knows at a hit when it hands it to the kernel.
template <class State>
struct Vertex {
    const Ray& ray;
    const Hit& hit;
    const State& st;
    const SurfaceHit& s;
    const Material& mat;
    const Vec3& kd;  // the diffuse colour after the texture
    const Vec3& ns;  // the shading normal after the bump
    const Vec3& tp;  // the throughput arriving, absorption along the ray included
    double cone;     // the ray cone's width here (texture filtering)
    int depth;       // 0: the first ray's hit
    size_t index;    // the ray's place in this bounce's stream
};

// The wavefront loop over `chunks` chunks. camera, samples and out: a camera kernel's.
// keep: the workers' lanes kept from call to call (MLT's steps, each a short call): their
// streams and scratch keep their capacity, so a call allocates nothing once they have
// grown. A lane's contents never carry over: every item is written before it is read.
template <class K>
RayCounts run_wavefront(const Scene& scene, K& kernel, size_t chunks, int threads, const Camera* camera = nullptr,
                        const SampleBatch* samples = nullptr, const SampleOutputs& out = {},
                        std::vector<Lane<K>>* keep = nullptr) {
    constexpr size_t kChunk = K::kChunk;
    threads = resolve_threads(threads);
    std::vector<Lane<K>> own;
    std::vector<Lane<K>>& lanes = keep ? *keep : own;
    if (lanes.size() < (size_t)threads) lanes.resize(threads);
    for (Lane<K>& ln : lanes) ln.counts = {};
    RTCScene rtc = scene.handle();
    const bool volumetric = scene.volumetric();
    const bool volumes = !scene.volumes().empty();
    parallel_for(chunks, threads, [&](size_t chunk, int w) {
        Lane<K>& ln = lanes[w];
        ln.chunk = chunk;
        ln.media_shadows = SamplesMedia<K>::value && volumetric;
        ln.rec = out.recorder;
        ln.rays.reset(kChunk * RaysPerItem<K>::value);
        ln.state.reset(kChunk * RaysPerItem<K>::value);
        if constexpr (K::kCamera) {
            ln.begin = chunk * kChunk;
            ln.n = std::min(kChunk, samples->count - ln.begin);
            auto& c = ln.cam;
            fill_chunk_samples(*samples, ln.begin, ln.n, c.film, c.ids);
            const bool pinhole = camera->type == LensType::Pinhole && camera->path.empty();
            if (pinhole) camera->directions(c.film, 5, ln.n, c.dir);  // the classic camera's, all at once
            for (size_t i = 0; i < ln.n; ++i) {
                if (out.film)
                    out.film[2 * (ln.begin + i)] = c.film[5 * i], out.film[2 * (ln.begin + i) + 1] = c.film[5 * i + 1];
                c.L[i] = {0, 0, 0};
                if (out.aov) write_miss_aov(out.aov + kAovFloats * (ln.begin + i));
                // Made in place, field by field: a Ray built aside and copied in was read
                // back in wider pieces than it was written, a stalled store forward a ray.
                Ray& r = ln.rays.push();
                const float* f = c.film + 5 * i;
                if (pinhole) {
                    r.o = camera->eye, r.d = c.dir[i], r.tmax = INFINITY;
                } else if (!camera->generate_at(f[4], f[0], f[1], f[2], f[3], r)) {
                    ln.rays.pop();
                    continue;  // outside a fisheye's circle
                }
                r.time = f[4];
                kernel.primary(ln, ln.state.push(), r, (uint32_t)i);
            }
        } else {
            kernel.start(ln);
        }
        ln.counts.primary += ln.rays.size;
        for (int depth = 0; ln.rays.size > 0; ++depth) {
            const size_t m = ln.rays.size;
            if (depth > 0) ln.counts.secondary += m;
            if (ln.hits.size() < m) ln.hits.resize(m);
            intersect_stream(rtc, ln.rays.data(), m, ln.hits.data(), K::kCoherentPrimary && depth == 0);
            const size_t next = kernel.next_capacity(m, depth), shadows = kernel.shadow_capacity(m);
            ln.next_rays.reset(next);
            ln.next_state.reset(next);
            ln.shadow_rays.reset(shadows);
            ln.shadow.reset(shadows);
            if (ln.media_shadows) ln.shadow_media.reset(shadows);
            if constexpr (K::kCamera)
                if (RT_RECORDING(ln.rec)) ln.rec->begin_bounce(ln.rays.data(), ln.state.data(), m, depth, ln.begin);
            kernel.bounce(ln, m, depth);
            for (size_t i = 0; i < m; ++i) {
                const Ray& ray = ln.rays[i];
                const auto& st = ln.state[i];
                const Hit& h = ln.hits[i];
                // Beer-Lambert along the stretch just travelled, inside the innermost solid.
                Vec3 tp = st.throughput;
                int32_t inside = st.media.top();
                if (inside >= 0) tp *= beer_lambert(scene.materials[inside].absorption, h.hit() ? h.t : INFINITY);
                if (volumetric)
                    if (const Medium* med = scene.medium_in(inside)) {
                        if constexpr (SamplesMedia<K>::value) {
                            if (RT_RECORDING(ln.rec)) ln.rec->select(i);
                            if (kernel.medium(ln, ray, h, st, *med, tp, i)) continue;
                        } else {
                            tp *= medium_transmittance(scene, *med, st.media.top_solid(), ray, h.hit() ? h.t : INFINITY,
                                                       nullptr);
                        }
                    }
                // Volumes on the way to the hit (or out of the scene): their light joins the
                // sample (a camera subpath's), the rest of the path is dimmed by them.
                Vec3 glow{0, 0, 0};
                bool glows = false;
                if (volumes) {
                    double tv = 1;
                    if constexpr (K::kCamera) glows = camera_ray(kernel, st);
                    volume_along(scene, ray, h.hit() ? (double)h.t : (double)ray.tmax, glows, glow, tv);
                    if constexpr (K::kCamera)
                        if (glows) {
                            glow *= tp;
                            ln.cam.L[st.sample] += glow;
                        }
                    tp = tp * tv;
                }
                if (!h.hit()) {
                    if (RT_RECORDING(ln.rec)) {
                        ln.rec->at(i, tp, h);
                        if (glows) ln.rec->term(TermKind::Volume, glow);
                    }
                    kernel.miss(ln, ray, st, tp, depth);
                    continue;
                }
                SurfaceHit s = scene.surface(ray, h, false);
                const Material& mat = scene.materials[s.material];
                const double cone = st.cone_width + kernel.spread * h.t;
                Vec3 kd, ns;
                textured_surface(scene, mat, s, ray.d, cone, kd, ns);
                if constexpr (K::kCamera)
                    if (out.aov && depth == 0 && camera_ray(kernel, st))
                        write_hit_aov(out.aov + kAovFloats * (ln.begin + st.sample), kd, ns, h);
                if (RT_RECORDING(ln.rec)) {
                    ln.rec->at(i, tp, h, &s, &kd, &ns);
                    if (glows) ln.rec->term(TermKind::Volume, glow);
                }
                kernel.hit(ln, Vertex<typename K::State>{ray, h, st, s, mat, kd, ns, tp, cone, depth, i});
            }
            const size_t ns = ln.shadow_rays.size;
            if (ns) {
                if (ln.blocked.size() < ns) ln.blocked.resize(ns);
                const Vec3* transmittance = nullptr;
                if (ln.media_shadows) {
                    trace_medium_shadows(scene, ln.shadow_rays.data(), ln.shadow_media.data(), ns, ln.blocked.data(),
                                         ln.crossings, ln.counts, kernel.transparent_shadows,
                                         !DeterministicMedia<K>::value);
                    transmittance = ln.crossings.transmittance.data();
                } else if (kernel.transparent_shadows) {
                    trace_transparent_shadows(scene, ln.shadow_rays.data(), ns, ln.blocked.data(), ln.crossings,
                                              ln.counts);
                    transmittance = ln.crossings.transmittance.data();
                } else {
                    occluded_stream(rtc, ln.shadow_rays.data(), ns, reinterpret_cast<bool*>(ln.blocked.data()));
                }
                if (volumes)
                    transmittance = volume_shadows(scene, ln.shadow_rays.data(), ns, ln.blocked.data(), transmittance,
                                                   ln.volume_tr);
                if (RT_RECORDING(ln.rec))
                    ln.rec->shadow_results(scene, ln.shadow_rays.data(), ns, ln.blocked.data(), transmittance);
                for (size_t k = 0; k < ns; ++k)
                    if (!ln.blocked[k]) {
                        if (RT_RECORDING(ln.rec)) ln.rec->at_shadow_ray(k);
                        kernel.unblocked(ln, k, transmittance);
                    }
                ln.counts.shadow += ns;
            }
            if (RT_RECORDING(ln.rec)) ln.rec->end_bounce();
            std::swap(ln.rays, ln.next_rays);
            std::swap(ln.state, ln.next_state);
        }
        kernel.finish(ln);
        if constexpr (K::kCamera)
            if (RT_RECORDING(ln.rec)) ln.rec->finish(ln.cam.L, ln.cam.film, 5, ln.n);
        if constexpr (K::kCamera)
            if (out.radiance) store_radiance(ln.cam.L, ln.n, out.radiance + 3 * ln.begin);
    });
    return total_counts(lanes);
}

// A camera kernel over every sample of a batch (keep: run_wavefront's).
template <class K>
RayCounts render_samples(const Scene& scene, const Camera& camera, const SampleBatch& samples, K& kernel, int threads,
                         const SampleOutputs& out, std::vector<Lane<K>>* keep = nullptr) {
    static_assert(K::kCamera, "a camera kernel");
    const size_t chunks = (samples.count + K::kChunk - 1) / K::kChunk;
    return run_wavefront(scene, kernel, chunks, threads, &camera, &samples, out, keep);
}

}  // namespace rt
