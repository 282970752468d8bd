// Wavefront over a chunk of samples, like the Whitted integrator: each bounce's rays go to
// Embree as one stream, and each path carries its throughput, so the estimate
//     L = sum over vertices of throughput * (emitted, MIS-weighted + light sample, MIS-weighted)
// is summed straight into its sample. A vertex's light sample becomes a shadow ray traced
// with the others of its bounce; its contribution counts if nothing blocks it.
#include "integrators/path.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "lights/light_sampler.h"
#include "parallel.h"
#include "shading/bsdf.h"

namespace rt {

namespace {

constexpr size_t kChunk = 256;

// Laid out to pack (120 bytes): a continued path writes one a bounce.
struct PathState {
    Vec3 throughput;
    Vec3 prev_p;        // the vertex the ray left, and the BSDF density of its direction:
    double prev_pdf;    // what an emitter it hits weighs light sampling against
    double cone_width;  // ray cone width at the ray's origin, for texture filtering
    double eta_scale;   // undoes refraction's radiance scaling for the roulette
    MediumStack media;
    uint32_t sample;  // index within the chunk
    uint32_t hash;    // sample_hash of (seed, pixel, sample index): the hashed vertices' values
    bool prev_delta;  // the direction came from a mirror or smooth glass: no light sample could
};

struct ShadowQuery {
    uint32_t sample;
    Vec3 contribution;  // added if the shadow ray reaches the light
};

struct alignas(64) Worker {
    Stream<Ray> rays, next_rays, shadow_rays;
    Stream<PathState> state, next_state;
    Stream<ShadowQuery> shadow;
    std::vector<Hit> hits;
    std::vector<char> blocked;
    std::vector<uint32_t> nearest;  // photons of a caustic estimate
    RayCounts counts;
    // The sampler values of a bounce's vertices, u[value][ray]: light u1, u2, pick,
    // roulette, BSDF u1, u2, lobe (and one unused), drawn by draw_vertex_values.
    float u[kPathDimsPerVertex][kChunk];
};

// The sampler values of the m vertices the bounce at `depth` shades, for all of them at
// once, in loops over the rays that the compiler vectorises: a value a vertex at a time
// cost the path tracer about a seventh of its time. With the Sobol sampler the first
// vertex draws Sobol values (sobol_group_block); the others hash their sample's hash with
// each dimension's key (random_value_of), as the stratified sampler does at every vertex.
//
// Only the values whose bit is set in `used` are drawn (a Cornell box's first vertex needs
// five of the eight: one light leaves the pick unused, and the roulette waits); the others
// are set to 0.5, which nothing reads.
void draw_vertex_values(Worker& wk, size_t m, int depth, const SampleBatch& samples, size_t begin,
                        const PathSettings& settings, uint32_t used) {
    for (uint32_t k = 0; k < kPathDimsPerVertex; ++k)
        if (!(used >> k & 1)) std::fill(wk.u[k], wk.u[k] + m, 0.5f);
    const uint32_t dim = kPathDimBase + kPathDimsPerVertex * (uint32_t)depth;
    if (depth == 0 && settings.sampler == SamplerKind::Sobol) {
        for (size_t b = 0; b < m; b += kSobolBlock) {
            uint32_t pixel[kSobolBlock], index[kSobolBlock];
            size_t c = std::min(kSobolBlock, m - b);
            for (size_t k = 0; k < c; ++k) sample_id(samples, begin + wk.state[b + k].sample, pixel[k], index[k]);
            for (uint32_t g = 0; g < 2; ++g)
                sobol_group_block(settings.seed, pixel, index, c, dim / 4 + g, &wk.u[4 * g][b], kChunk,
                                  used >> (4 * g) & 0xf);
        }
        return;
    }
    uint32_t hash[kChunk];
    for (size_t i = 0; i < m; ++i) hash[i] = wk.state[i].hash;
    for (uint32_t k = 0; k < kPathDimsPerVertex; ++k) {
        if (!(used >> k & 1)) continue;
        const uint32_t key = dim_key(dim + k);
        float* u = wk.u[k];
        for (size_t i = 0; i < m; ++i) u[i] = to_unit(mix32(hash[i] ^ key));
    }
}

// The caustic radiance toward wo at x: sum of f Phi over the k nearest photons / (pi r^2).
Vec3 caustic_estimate(const CausticMap& c, const Bsdf& bsdf, const Vec3& x, const Vec3& ns, int k, double max_r2,
                      std::vector<uint32_t>& nearest) {
    double r2;
    c.map.knn(x, k, max_r2, nearest, r2);
    if (nearest.empty() || !(r2 > 0) || !std::isfinite(r2)) return {0, 0, 0};
    Vec3 sum{0, 0, 0};
    for (uint32_t i : nearest) {
        const Photon& p = c.map.photons()[i];
        double cos_i = dot(p.wi, ns), pdf;
        if (cos_i <= 0) continue;
        sum += bsdf.eval(p.wi, pdf) * (1.0 / cos_i) * p.power;  // eval gives f |cos|
    }
    return sum / (M_PI * r2);
}

}  // namespace

RayCounts render_path(const Scene& scene, const Camera& camera, const SampleBatch& samples,
                      const PathSettings& settings, float* radiance_out, float* aov_out) {
    const size_t count = samples.count;
    int threads = resolve_threads(settings.threads);
    std::vector<Worker> workers(threads);
    size_t chunks = (count + kChunk - 1) / kChunk;
    RTCScene rtc = scene.handle();
    const std::vector<AreaLight>& area = lights_or_none(settings.area_lights);
    const Background& sky = settings.background;
    LightSampler lights(scene.lights, area, scene.materials, sky);
    const double spread = cone_spread(camera, settings.texture_filtering);
    const CausticMap* caustics = settings.caustics.get();
    const double photon_r2 = caustics ? caustics->radius * caustics->radius : 0.0;

    parallel_for(chunks, threads, [&](size_t chunk, int w) {
        Worker& wk = workers[w];
        size_t begin = chunk * kChunk, n = std::min(kChunk, count - begin);
        Vec3 L[kChunk];
        wk.rays.reset(kChunk);
        wk.state.reset(kChunk);
        for (size_t i = 0; i < n; ++i) {
            L[i] = {0, 0, 0};
            if (aov_out) write_miss_aov(aov_out + kAovFloats * (begin + i));
            Ray r;
            if (!camera_ray(camera, samples, begin + i, r)) continue;  // outside a fisheye's circle
            uint32_t pixel, index;
            sample_id(samples, begin + i, pixel, index);
            wk.rays.push() = r;
            wk.state.push() = {{1, 1, 1}, r.o, 0.0, 0.0, 1.0, {}, (uint32_t)i, sample_hash(settings.seed, pixel, index),
                               true};
        }
        wk.counts.primary += wk.rays.size;
        for (int depth = 0; wk.rays.size > 0; ++depth) {
            size_t m = wk.rays.size;
            if (depth > 0) wk.counts.secondary += m;
            if (wk.hits.size() < m) wk.hits.resize(m);
            intersect_stream(rtc, wk.rays.data(), m, wk.hits.data(), depth == 0);
            wk.next_rays.reset(m);
            wk.next_state.reset(m);
            wk.shadow_rays.reset(m);
            wk.shadow.reset(m);
            // This bounce's hits are path vertex depth + 1 (counting segments from the camera).
            const bool last = depth + 1 >= settings.max_depth;
            if (!last) {
                // Light u1, u2, BSDF u1, u2 and lobe always; the pick with several lights,
                // the roulette once it plays.
                uint32_t used =
                    0x73u | (lights.picks() ? 1u << 2 : 0u) | (depth + 1 >= settings.rr_depth ? 1u << 3 : 0u);
                draw_vertex_values(wk, m, depth, samples, begin, settings, used);
            }
            for (size_t i = 0; i < m; ++i) {
                const Ray& ray = wk.rays[i];
                const PathState& st = wk.state[i];
                const Hit& h = wk.hits[i];
                Vec3 tp = st.throughput;
                int32_t inside = st.media.top();
                if (inside >= 0) tp *= beer_lambert(scene.materials[inside].absorption, h.hit() ? h.t : INFINITY);
                if (!h.hit()) {
                    Vec3 le = sky.radiance(ray.d);
                    if (max_component(le) > 0) {
                        double wgt = st.prev_delta ? 1.0 : power_heuristic(st.prev_pdf, lights.background_pdf(ray.d));
                        L[st.sample] += tp * le * wgt;
                    }
                    continue;
                }
                SurfaceHit s = scene.surface(ray, h, false);
                const Material& mat = scene.materials[s.material];
                double cone = st.cone_width + spread * h.t;
                Vec3 kd, ns;
                textured_surface(scene, mat, s, ray.d, cone, kd, ns);
                if (aov_out && depth == 0) write_hit_aov(aov_out + kAovFloats * (begin + st.sample), kd, ns, h);
                if (s.front && mat.emissive()) {
                    double wgt =
                        st.prev_delta
                            ? 1.0
                            : power_heuristic(st.prev_pdf, lights.emitter_pdf(s.solid, ray.time, st.prev_p, s.p, s.ng));
                    L[st.sample] += tp * mat.emission * wgt;
                }
                if (last) continue;

                // The media on either side, for a dielectric (as in the Whitted integrator).
                double eta_i = 1.0, eta_t = 1.0;
                // (Built only at a transparent surface: copying a stack for every vertex,
                // and again into the next state, was a twentieth of the render.)
                const bool crossing = mat.transparent();
                MediumStack after;
                if (crossing) after = cross_interface(scene, st.media, s, mat, eta_i, eta_t);
                const Vec3 wo = -ray.d;
                Bsdf bsdf(mat, kd, ns, s.ng, wo, eta_i, eta_t, true);
                float ul[4], ub[4];  // light u1, u2, pick, roulette; BSDF u1, u2, lobe
                for (uint32_t k = 0; k < 4; ++k) {
                    ul[k] = wk.u[k][i];
                    ub[k] = wk.u[4 + k][i];
                }
                const double eps = surface_epsilon(s.p, h.t);

                // Next-event estimation: one light, weighed against the BSDF's own sampling.
                LightSample ls;
                if (bsdf.continuous() && lights.sample(s.p, ray.time, ul[2], ul[0], ul[1], ls)) {
                    double pdf_bsdf;
                    Vec3 f = bsdf.eval(ls.dir, pdf_bsdf);
                    if (max_component(f) > 0) {
                        double wgt = ls.pdf > 0 && !caustics ? power_heuristic(ls.pdf, pdf_bsdf) : 1.0;
                        Vec3 c = tp * f * ls.li * wgt;
                        if (max_component(c) > 0) {
                            // The shadow ray leaves from off the surface; aimed at the light's
                            // sample point from there (not parallel to ls.dir, which would meet
                            // a grazing emitter's own surface before the point), and stopping
                            // short of it.
                            Vec3 o = s.p + s.ng * (dot(ls.dir, s.ng) > 0 ? eps : -eps), dir = ls.dir;
                            double tmax = ls.dist;
                            if (std::isfinite(tmax)) {
                                Vec3 y = s.p + ls.dir * ls.dist, to = y - o;
                                double len = length(to);
                                dir = to / len;
                                tmax = len - 2.0 * surface_epsilon(y, ls.dist);
                            }
                            if (tmax > 0) {
                                wk.shadow_rays.push() = {o, dir, tmax, ray.time};
                                wk.shadow.push() = {st.sample, c};
                            }
                        }
                    }
                }

                if (caustics && bsdf.continuous())
                    L[st.sample] +=
                        tp * caustic_estimate(*caustics, bsdf, s.p, ns, settings.photon_k, photon_r2, wk.nearest);

                // Continue the path by sampling the BSDF (with a caustic map, only through
                // mirrors and glass: the map and the light sample stand for the rest).
                BsdfSample bs;
                if (!bsdf.sample(ub[2], ub[0], ub[1], bs) || (caustics && !bs.delta)) continue;
                Vec3 next = tp * bs.weight;
                double eta_scale = st.eta_scale;
                if (bs.transmitted) eta_scale /= bsdf.radiance_scale();
                // Russian roulette: a path continues with probability q (its throughput,
                // refraction's scaling undone, at most 0.95) and is weighted by 1/q.
                if (depth + 1 >= settings.rr_depth) {
                    double q = std::min(0.95, max_component(next) * eta_scale);
                    if (!(ul[3] < q)) continue;
                    next = next / q;
                }
                if (!(max_component(next) > 0)) continue;
                Vec3 o = s.p + s.ng * (bs.transmitted ? -eps : eps);
                Ray& nr = wk.next_rays.push();
                nr.o = o, nr.d = bs.wi, nr.tmax = INFINITY, nr.time = ray.time;
                PathState& nx = wk.next_state.push();  // field by field: no temporary to copy
                nx.throughput = next;
                nx.prev_p = s.p;
                nx.prev_pdf = bs.pdf;
                nx.cone_width = cone;
                nx.eta_scale = eta_scale;
                nx.media = crossing && bs.transmitted ? after : st.media;
                nx.sample = st.sample;
                nx.hash = st.hash;
                nx.prev_delta = bs.delta;
            }
            size_t ns = wk.shadow_rays.size;
            if (ns) {
                if (wk.blocked.size() < ns) wk.blocked.resize(ns);
                occluded_stream(rtc, wk.shadow_rays.data(), ns, reinterpret_cast<bool*>(wk.blocked.data()));
                for (size_t k = 0; k < ns; ++k)
                    if (!wk.blocked[k]) L[wk.shadow[k].sample] += wk.shadow[k].contribution;
                wk.counts.shadow += ns;
            }
            std::swap(wk.rays, wk.next_rays);
            std::swap(wk.state, wk.next_state);
        }
        // A sample that went non-finite (a degenerate surface record, say) would spoil its
        // pixel for good: it counts as black instead, as in pbrt.
        for (size_t i = 0; i < n; ++i)
            if (!std::isfinite(L[i].x + L[i].y + L[i].z)) L[i] = {0, 0, 0};
        store_radiance(L, n, radiance_out + 3 * begin);
    });
    return total_counts(workers);
}

}  // namespace rt
