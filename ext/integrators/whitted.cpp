// Works chunk by chunk over the samples: each chunk's rays go to Embree as a stream
// (packets of 16) one bounce at a time, which is what makes packets usable in a recursive
// tracer: the recursion "colour = local + reflect * colour(reflected ray)" is linear, so
// each ray carries its throughput and adds what it finds straight into its sample.
#include "integrators/whitted.h"

#include <atomic>
#include <vector>

#include "lights/sphere_light.h"
#include "parallel.h"
#include "shading/fresnel.h"
#include "shading/glossy.h"
#include "shading/phong.h"

namespace rt {

namespace {

constexpr size_t kChunk = 256;  // samples a work item: 16 packets of primary rays
// Rays a chunk may carry into one bounce. Glass splits every ray in two; with physical
// materials (reflect + transmit <= 1) the throughput cut-off keeps the count near
// 1 / min_throughput per sample at worst, but a material that amplifies could double it
// every bounce. Past this many, further secondary rays of the chunk are not traced (the
// same ones at any thread count: a chunk is processed in order).
constexpr size_t kMaxChunkRays = 64 * kChunk;

struct PathState {
    Vec3 throughput;
    uint32_t sample;    // index within the chunk
    double cone_width;  // ray cone width at the ray's origin (scene units), for texture filtering
    MediumStack media;
    uint32_t branch = 0;  // which of the first bounce's glossy rays this one descends from
};

// A lit point waiting for its shadow rays: shading is done only for the unblocked ones.
struct ShadePoint {
    Vec3 origin;  // hit point moved off the surface
    Vec3 ns, v;   // shading normal (after bumps), unit vector to the viewer
    Vec3 throughput;
    Vec3 kd;  // diffuse colour after the texture
    int32_t material;
    uint32_t sample;
};

// What arrives at the point if nothing blocks the ray: emitted * falloff, shaded by Phong.
struct ShadowQuery {
    uint32_t point;  // index into the chunk's ShadePoints
    double weight;   // 1, or 1/samples for one of a spherical or area light's shadow rays
    Vec3 emitted;    // a point light's colour; an area light's L_e times the solid angle the sample stands for
    double falloff;  // a point light's 1 / (c0 + c1 d + c2 d^2); 1 for an area light
    Vec3 transmittance{1, 1, 1};  // through the transparent surfaces the shadow ray crossed
};

// What one thread reuses from chunk to chunk. Cache-line aligned so that neighbouring
// workers in the vector below never share a line.
struct alignas(64) Worker {
    Stream<Ray> rays, next_rays, shadow_rays;
    Stream<PathState> state, next_state;
    Stream<ShadePoint> points;
    Stream<ShadowQuery> shadow;
    std::vector<Hit> hits;
    std::vector<char> blocked;
    Stream<Ray> pass_rays;        // shadow rays continuing past transparent surfaces
    Stream<uint32_t> pass_index;  // ... and the shadow query each continues
    std::vector<Hit> pass_hits;
    RayCounts counts;
};

}  // namespace

Vec3 background(const WhittedSettings& s, const Camera& c, const Vec3& d) {
    if (s.environment.present()) return s.environment.lookup(d);
    double t = 0.5 * (dot(d, c.up) + 1.0);
    return s.background_bottom * (1.0 - t) + s.background_top * t;
}

namespace {

// Shadow rays where the scene has transparent solids: each is traced surface by surface.
// A transparent surface lets the light through, tinted by its transmit colour (and, on
// leaving a solid, by its absorption along the stretch inside); an opaque one blocks it.
// Light is not bent on the way (no caustics) and Fresnel loss is not counted.
constexpr int kMaxShadowCrossings = 8;

void trace_transparent_shadows(const Scene& scene, Worker& wk, size_t ns) {
    RTCScene rtc = scene.handle();
    wk.pass_rays.reset(ns);
    wk.pass_index.reset(ns);
    for (size_t k = 0; k < ns; ++k) {
        wk.blocked[k] = 0;
        wk.pass_rays.push() = wk.shadow_rays[k];
        wk.pass_index.push() = (uint32_t)k;
    }
    for (int round = 0; round < kMaxShadowCrossings && wk.pass_rays.size; ++round) {
        size_t m = wk.pass_rays.size;
        if (wk.pass_hits.size() < m) wk.pass_hits.resize(m);
        intersect_stream(rtc, wk.pass_rays.data(), m, wk.pass_hits.data(), false);
        if (round > 0) wk.counts.shadow += m;
        size_t kept = 0;
        for (size_t i = 0; i < m; ++i) {
            const Ray& r = wk.pass_rays[i];
            const Hit& h = wk.pass_hits[i];
            uint32_t k = wk.pass_index[i];
            if (!h.hit()) continue;  // reached the light
            SurfaceHit s = scene.surface(r, h);
            const Material& mat = scene.materials[s.material];
            ShadowQuery& q = wk.shadow[k];
            if (!mat.transparent()) {
                wk.blocked[k] = 1;
                continue;
            }
            q.transmittance *= mat.transmit;
            if (!s.front) q.transmittance *= beer_lambert(mat.absorption, h.t);
            if (max_component(q.transmittance) <= 0) {
                wk.blocked[k] = 1;
                continue;
            }
            double eps = surface_epsilon(s.p, h.t);
            Vec3 o = s.p + r.d * eps;
            double left = r.tmax - h.t - eps;
            if (!(left > 0)) continue;
            wk.pass_rays[kept] = {o, r.d, left, r.time};
            wk.pass_index[kept] = k;
            ++kept;
        }
        wk.pass_rays.size = kept;
        wk.pass_index.size = kept;
    }
    for (size_t i = 0; i < wk.pass_rays.size; ++i) wk.blocked[wk.pass_index[i]] = 1;  // too many crossings
}

}  // namespace

RayCounts render_whitted(const Scene& scene, const Camera& camera, const SampleBatch& samples,
                         const WhittedSettings& settings, float* radiance_out, float* aov_out) {
    const size_t count = samples.count;
    int threads = resolve_threads(settings.threads);
    std::vector<Worker> workers(threads);
    size_t chunks = (count + kChunk - 1) / kChunk;
    RTCScene rtc = scene.handle();
    bool any_transparent = false;
    for (const Material& m : scene.materials) any_transparent |= m.transparent();
    const double spread = cone_spread(camera, settings.texture_filtering);
    // Shadow rays a lit point may need (a spherical light takes `samples` of them), and
    // each light's first sampler dimension pair within a bounce: the dimensions of light li,
    // shadow ray k, bounce depth are 8 + 2 (depth * light_rays + first_ray[li] + k) and +1.
    size_t light_rays = 0;
    std::vector<uint32_t> first_ray;
    for (const PointLight& l : scene.lights) {
        first_ray.push_back((uint32_t)light_rays);
        light_rays += l.radius > 0 ? (size_t)l.samples : 1;
    }
    // Area lights (emissive primitives) follow the point lights in the same numbering.
    const std::vector<AreaLight>& area = lights_or_none(settings.area_lights);
    for (const AreaLight& a : area) {
        first_ray.push_back((uint32_t)light_rays);
        light_rays += (size_t)scene.materials[a.material].light_samples;
    }
    // Glossy rays a first-bounce hit may spawn, and where their dimensions start: past every
    // light dimension of every bounce. Ray k of the first bounce (its branch) at depth d
    // draws its reflected lobe from g0 + 4 (d G + k) (+1) and its refracted lobe from +2, +3.
    uint32_t glossy = 1;
    for (const Material& m : scene.materials)
        if (m.roughness > 0) glossy = std::max(glossy, (uint32_t)m.glossy_samples);
    const uint32_t g0 = 8 + 2 * (uint32_t)((size_t)(settings.max_depth + 1) * light_rays);

    parallel_for(chunks, threads, [&](size_t chunk, int w) {
        Worker& wk = workers[w];
        size_t begin = chunk * kChunk, n = std::min(kChunk, count - begin);
        Vec3 L[kChunk];
        const size_t lights = scene.lights.size();
        wk.rays.reset(kChunk);
        wk.state.reset(kChunk);
        for (size_t i = 0; i < n; ++i) {
            L[i] = {0, 0, 0};
            if (aov_out) write_miss_aov(aov_out + kAovFloats * (begin + i));
            Ray r;
            if (!camera_ray(camera, samples, begin + i, r)) continue;  // outside a fisheye's circle
            wk.rays.push() = r;
            PathState& ps = wk.state.push();
            ps = {{1, 1, 1}, (uint32_t)i, 0.0, {}};
        }
        wk.counts.primary += wk.rays.size;
        AreaLight moving_now;  // a moving area light where it is at the current ray's time
        for (int depth = 0; wk.rays.size > 0; ++depth) {
            size_t m = wk.rays.size;
            if (depth > 0) wk.counts.secondary += m;
            if (wk.hits.size() < m) wk.hits.resize(m);
            intersect_stream(rtc, wk.rays.data(), m, wk.hits.data(), depth == 0);
            // A hit on glass spawns up to two rays (reflected and refracted), each `glossy`
            // of them at a rough first bounce.
            const uint32_t spread_rays = depth == 0 ? glossy : 1;
            wk.next_rays.reset(2 * m * spread_rays);
            wk.next_state.reset(2 * m * spread_rays);
            const size_t room = kMaxChunkRays;
            wk.shadow_rays.reset(m * light_rays);
            wk.shadow.reset(m * light_rays);
            wk.points.reset(m);
            for (size_t i = 0; i < m; ++i) {
                const Ray& ray = wk.rays[i];
                const PathState& st = wk.state[i];
                const Hit& h = wk.hits[i];
                // Beer-Lambert along the stretch just travelled, inside the innermost solid.
                Vec3 tp = st.throughput;
                int32_t inside = st.media.top();
                if (inside >= 0) tp *= beer_lambert(scene.materials[inside].absorption, h.hit() ? h.t : INFINITY);
                if (!h.hit()) {
                    L[st.sample] += tp * background(settings, camera, ray.d);
                    continue;
                }
                SurfaceHit s = scene.surface(ray, h, false);
                const Material& mat = scene.materials[s.material];
                double cone = st.cone_width + spread * h.t;
                Vec3 kd, ns;
                textured_surface(scene, mat, s, ray.d, cone, kd, ns);
                if (aov_out && depth == 0) write_hit_aov(aov_out + kAovFloats * (begin + st.sample), kd, ns, h);
                L[st.sample] += tp * kd * settings.ambient;
                // An emitter is seen (by the camera, in mirrors, through glass) from its front.
                if (s.front && mat.emissive()) L[st.sample] += tp * mat.emission;
                double eps = surface_epsilon(s.p, h.t);
                Vec3 origin = s.p + s.ng * eps;
                uint32_t point = (uint32_t)wk.points.size;
                const size_t g = begin + st.sample;
                uint32_t pixel, index;
                sample_id(samples, g, pixel, index);
                wk.points.push() = {origin, ns, -ray.d, tp, kd, s.material, st.sample};
                // Lights behind the surface get no shadow ray.
                for (uint32_t li = 0; li < lights; ++li) {
                    const PointLight& light = scene.lights[li];
                    Vec3 to = light.position - origin;
                    double dist = length(to);
                    if (!(dist > 0)) continue;
                    if (light.radius > 0 && dist > light.radius) {
                        // A spherical light: `samples` shadow rays into the cone it fills, each
                        // direction from the sampler's dimensions for this (pixel, sample).
                        for (int k = 0; k < light.samples; ++k) {
                            uint32_t dim = 8 + 2 * (uint32_t)((size_t)depth * light_rays + first_ray[li] + k);
                            float u1, u2;
                            sample_pair(settings.sampler, settings.seed, pixel, index, dim, u1, u2);
                            ConeSample c = sample_sphere_cone(to, dist, light.radius, u1, u2);
                            if (dot(ns, c.dir) <= 0) continue;
                            wk.shadow_rays.push() = {origin, c.dir, c.dist * (1.0 - 1e-7), ray.time};
                            wk.shadow.push() = {point, 1.0 / light.samples, light.colour, light.attenuation(dist)};
                        }
                        continue;
                    }
                    Vec3 l = to / dist;
                    if (dot(ns, l) <= 0) continue;
                    // Stop just short of the light, which is not geometry but must not be passed.
                    wk.shadow_rays.push() = {origin, l, dist * (1.0 - 1e-7), ray.time};
                    wk.shadow.push() = {point, 1.0, light.colour, light.attenuation(dist)};
                }
                // Area lights: light_samples points on each emitter (lights/area_light.h).
                for (size_t ai = 0; ai < area.size(); ++ai) {
                    const AreaLight& al = area[ai].motion ? (moving_now = moved(area[ai], ray.time)) : area[ai];
                    const Material& em = scene.materials[al.material];
                    const uint32_t li = (uint32_t)(lights + ai);  // its place in first_ray
                    for (int k = 0; k < em.light_samples; ++k) {
                        uint32_t dim = 8 + 2 * (uint32_t)((size_t)depth * light_rays + first_ray[li] + k);
                        float u1, u2;
                        sample_pair(settings.sampler, settings.seed, pixel, index, dim, u1, u2);
                        EmitterSample e;
                        if (!sample_area_light(al, origin, u1, u2, e) || dot(ns, e.dir) <= 0) continue;
                        // Stop short of the emitter's own surface at the sample point.
                        double tmax = e.dist - 2.0 * surface_epsilon(origin + e.dir * e.dist, e.dist);
                        if (!(tmax > 0)) continue;
                        wk.shadow_rays.push() = {origin, e.dir, tmax, ray.time};
                        wk.shadow.push() = {point, 1.0 / em.light_samples, em.emission * e.weight, 1.0};
                    }
                }
                if (depth >= settings.max_depth || wk.next_rays.size + 2 * spread_rays > room) continue;
                // Glossy: `rays` perturbed copies of each ray below, each with 1/rays of its weight.
                const bool rough = mat.roughness > 0;
                const uint32_t rays = rough ? spread_rays : 1;
                const double alpha = glossy_alpha(mat.roughness);
                auto lobe = [&](uint32_t k, uint32_t which, double& u1, double& u2) {
                    uint32_t b = depth == 0 ? k : st.branch;
                    float f1, f2;
                    sample_pair(settings.sampler, settings.seed, pixel, index,
                                g0 + 4 * ((uint32_t)depth * glossy + b) + which, f1, f2);
                    u1 = f1, u2 = f2;
                };
                // Mirror weight, plus the Fresnel-reflected share of a transparent surface.
                Vec3 mirror = mat.reflect;
                if (mat.transparent()) {
                    double eta_i, eta_t;
                    MediumStack after = cross_interface(scene, st.media, s, mat, eta_i, eta_t);
                    double F = fresnel_dielectric(-dot(ray.d, ns), eta_i, eta_t);
                    Vec3 t_dir;
                    bool ok = F < 1.0 && refract(ray.d, ns, eta_i / eta_t, t_dir);
                    // A bumped normal can bend the refracted ray back out: use the face.
                    if (ok && dot(t_dir, s.ng) >= 0)
                        ok = refract(ray.d, s.ng, eta_i / eta_t, t_dir) && dot(t_dir, s.ng) < 0;
                    if (ok) {
                        mirror += mat.transmit * F;
                        Vec3 tt = tp * mat.transmit * (1.0 - F);
                        if (max_component(tt) >= settings.min_throughput) {
                            Vec3 tk = tt / (double)rays;
                            for (uint32_t k = 0; k < rays; ++k) {
                                Vec3 dir = t_dir;
                                if (rough) {
                                    double u1, u2;
                                    lobe(k, 2, u1, u2);
                                    dir = glossy_refract(ray.d, ns, s.ng, eta_i / eta_t, alpha, u1, u2, t_dir);
                                }
                                wk.next_rays.push() = {s.p - s.ng * eps, dir, INFINITY, ray.time};
                                PathState& ps = wk.next_state.push();
                                ps = {tk, st.sample, cone, after, depth == 0 && rough ? k : st.branch};
                            }
                        }
                    } else {
                        mirror += mat.transmit;  // total internal reflection
                    }
                }
                if (max_component(mirror) > 0) {
                    Vec3 tr = tp * mirror;
                    if (max_component(tr) >= settings.min_throughput) {
                        Vec3 r = normalize(reflect(ray.d, ns));
                        // A shading normal can mirror a ray below the real surface; use the face.
                        if (dot(r, s.ng) <= 0) r = normalize(reflect(ray.d, s.ng));
                        Vec3 trk = rough ? tr / (double)rays : tr;
                        for (uint32_t k = 0; k < rays; ++k) {
                            Vec3 dir = r;
                            if (rough) {
                                double u1, u2;
                                lobe(k, 0, u1, u2);
                                dir = glossy_reflect(ray.d, ns, s.ng, alpha, u1, u2);
                            }
                            wk.next_rays.push() = {origin, dir, INFINITY, ray.time};
                            PathState& ps = wk.next_state.push();
                            ps = {trk, st.sample, cone, st.media, depth == 0 && rough ? k : st.branch};
                        }
                    }
                }
            }
            size_t ns = wk.shadow_rays.size;
            if (ns) {
                if (wk.blocked.size() < ns) wk.blocked.resize(ns);
                if (any_transparent)
                    trace_transparent_shadows(scene, wk, ns);
                else
                    occluded_stream(rtc, wk.shadow_rays.data(), ns, reinterpret_cast<bool*>(wk.blocked.data()));
                for (size_t k = 0; k < ns; ++k) {
                    if (wk.blocked[k]) continue;
                    const ShadowQuery& q = wk.shadow[k];
                    const ShadePoint& pt = wk.points[q.point];
                    Vec3 c = phong(pt.kd, scene.materials[pt.material], pt.ns, wk.shadow_rays[k].d, pt.v) * q.emitted *
                             q.falloff;
                    L[pt.sample] += c * pt.throughput * (q.transmittance * q.weight);
                }
                wk.counts.shadow += ns;
            }
            std::swap(wk.rays, wk.next_rays);
            std::swap(wk.state, wk.next_state);
        }
        store_radiance(L, n, radiance_out + 3 * begin);
    });
    return total_counts(workers);
}

}  // namespace rt
