// The path tracer as a kernel of the wavefront driver (integrators/driver.h): at a hit, the
// emission it sees (MIS-weighted against the light sample that could have found it), one
// light sample as a shadow ray, and the path's continuation by a BSDF sample, so
//     L = sum over vertices of throughput * (emitted, MIS-weighted + light sample, MIS-weighted)
// is summed straight into its sample.
#include "integrators/path.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "integrators/driver.h"
#include "lights/light_sampler.h"
#include "sampling/dimensions.h"
#include "shading/bsdf.h"

namespace rt {

namespace {

// The dimensions of one path vertex, in the order they are handed out.
struct VertexDims {
    uint32_t light, pick, roulette, bsdf, lobe, distance, count;  // relative to the vertex's first
};
constexpr VertexDims vertex_layout() {
    Dims d(0);
    VertexDims v{};
    v.light = d.next_2d();
    v.pick = d.next_1d();
    v.roulette = d.next_1d();
    v.bsdf = d.next_2d();
    v.lobe = d.next_1d();
    v.distance = d.next_1d();  // in a medium, the free flight of the ray that ends here
    v.count = d.first();
    return v;
}
constexpr VertexDims kVertex = vertex_layout();
static_assert(kVertex.count == kPathDimsPerVertex && kVertex.count % 4 == 0, "a vertex is two Sobol groups");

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

struct PathKernel {
    static constexpr size_t kChunk = 256;
    static constexpr bool kCamera = true, kCoherentPrimary = true;
    static constexpr bool kSamplesMedia = true;  // medium() below

    // Laid out to pack (120 bytes): a continued path writes one a bounce.
    struct State {
        Vec3 throughput;
        Vec3 prev_p;        // the vertex the ray left, and the BSDF density of its direction:
        double prev_pdf;    // what an emitter it hits weighs light sampling against
        double cone_width;  // ray cone width at the ray's origin, for texture filtering
        double eta_scale;   // undoes refraction's radiance scaling for the roulette
        MediumStack media;
        uint32_t sample;  // index within the chunk
        uint32_t hash;    // sample_hash of (seed, pixel, sample index): the hashed vertices' values
        bool prev_delta;  // the direction came from a mirror or smooth glass: no light sample could
        uint8_t crossed;  // index-matched boundaries crossed since the last vertex
        uint16_t depth;   // scattering vertices before the ray: surfaces and media, not index-matched boundaries
    };
    static_assert(sizeof(State) == 120, "a state packs into 120 bytes");
    struct Shadow {
        uint32_t sample;
        Vec3 contribution;  // added if the shadow ray reaches the light
    };
    struct Scratch {
        std::vector<uint32_t> nearest;  // photons of a caustic estimate
        // Every path at one bounce has drawn the same dimensions, so one cursor a chunk
        // stands for each path's: each vertex takes kVertex.count.
        Dims dims{0};
        bool last = false;  // this bounce's hits end their paths (max_depth)
        // The sampler values of a bounce's vertices, u[value][ray] in kVertex's order,
        // drawn by draw_vertex_values.
        float u[kVertex.count][kChunk];
    };

    const Scene& scene;
    const PathSettings& settings;
    LightSampler lights;
    const Background& sky;
    double spread;
    bool transparent_shadows = false;
    const CausticMap* caustics;
    double photon_r2;
    // The scene has media or index-matched boundaries: a path's depth is then its own
    // (State::depth), not the bounce's, as a boundary crossing does not count.
    bool media;

    PathKernel(const Scene& sc, const Camera& camera, const PathSettings& st)
        : scene(sc),
          settings(st),
          lights(sc.lights, lights_or_none(st.area_lights), sc.materials, st.background),
          sky(st.background),
          spread(cone_spread(camera, st.texture_filtering)),
          caustics(st.caustics.get()),
          photon_r2(caustics ? caustics->radius * caustics->radius : 0.0),
          media(sc.volumetric()) {}

    void primary(Lane<PathKernel>& ln, State& st, const Ray& r, uint32_t i) {
        st = {{1, 1, 1}, r.o, 0.0, 0.0, 1.0, {}, i, sample_hash(settings.seed, ln.cam.pixel(i), ln.cam.index(i)),
              true,      0,   0};
    }
    size_t next_capacity(size_t m, int) const { return m; }
    size_t shadow_capacity(size_t m) const { return m; }

    // The sampler values of the m vertices the bounce shades, for all of them at once, in
    // loops over the rays that the compiler vectorises: a value a vertex at a time cost the
    // path tracer about a seventh of its time. With the Sobol sampler the first vertex
    // draws Sobol values (sobol_group_block); the others hash their sample's hash with each
    // dimension's key (random_value_of), as the stratified sampler does at every vertex.
    //
    // Only the values whose bit is set in `used` are drawn (a Cornell box's first vertex
    // needs five of the eight: one light leaves the pick unused, and the roulette waits);
    // the others are set to 0.5, which nothing reads.
    void draw_vertex_values(Lane<PathKernel>& ln, size_t m, int depth, uint32_t first, uint32_t used) {
        float(*u)[kChunk] = ln.scratch.u;
        for (uint32_t k = 0; k < kVertex.count; ++k)
            if (!(used >> k & 1)) std::fill(u[k], u[k] + m, 0.5f);
        if (depth == 0 && settings.sampler == SamplerKind::Sobol) {
            for (size_t b = 0; b < m; b += kSobolBlock) {
                uint32_t pixel[kSobolBlock], index[kSobolBlock];
                size_t c = std::min(kSobolBlock, m - b);
                for (size_t k = 0; k < c; ++k) {
                    const uint32_t s = ln.state[b + k].sample;
                    pixel[k] = ln.cam.pixel(s), index[k] = ln.cam.index(s);
                }
                for (uint32_t g = 0; g < kVertex.count / 4; ++g)
                    sobol_group_block(settings.seed, pixel, index, c, first / 4 + g, &u[4 * g][b], kChunk,
                                      used >> (4 * g) & 0xf);
            }
            return;
        }
        uint32_t hash[kChunk];
        for (size_t i = 0; i < m; ++i) hash[i] = ln.state[i].hash;
        for (uint32_t k = 0; k < kVertex.count; ++k) {
            if (!(used >> k & 1)) continue;
            const uint32_t key = dim_key(first + k);
            float* uk = u[k];
            for (size_t i = 0; i < m; ++i) uk[i] = to_unit(mix32(hash[i] ^ key));
        }
    }

    // This bounce's hits are path vertex depth + 1 (counting segments from the camera).
    void bounce(Lane<PathKernel>& ln, size_t m, int depth) {
        if (depth == 0) ln.scratch.dims = Dims(kCameraDims);
        const uint32_t first = ln.scratch.dims.take(kVertex.count).first();
        ln.scratch.last = !media && depth + 1 >= settings.max_depth;
        if (ln.scratch.last) return;
        // Light u1, u2, BSDF u1, u2 and lobe always; the pick with several lights, the
        // roulette once it plays; in a volumetric scene the free-flight distance (and the
        // roulette: a path's depth may be less than the bounce's).
        uint32_t used = 3u << kVertex.light | 3u << kVertex.bsdf | 1u << kVertex.lobe;
        if (lights.picks()) used |= 1u << kVertex.pick;
        if (media || depth + 1 >= settings.rr_depth) used |= 1u << kVertex.roulette;
        if (media) used |= 1u << kVertex.distance;
        draw_vertex_values(ln, m, depth, first, used);
    }

    void miss(Lane<PathKernel>& ln, const Ray& ray, const State& st, const Vec3& tp, int) {
        Vec3 le = sky.radiance(ray.d);
        if (max_component(le) > 0) {
            double wgt = st.prev_delta ? 1.0 : power_heuristic(st.prev_pdf, lights.background_pdf(ray.d));
            ln.cam.L[st.sample] += tp * le * wgt;
            if (RT_RECORDING(ln.rec)) ln.rec->term(TermKind::Background, tp * le * wgt, wgt);
        }
    }

    void hit(Lane<PathKernel>& ln, const Vertex<State>& v) {
        const Ray& ray = v.ray;
        const State& st = v.st;
        const SurfaceHit& s = v.s;
        const Material& mat = v.mat;
        const Vec3& tp = v.tp;
        const size_t i = v.index;
        Vec3& L = ln.cam.L[st.sample];
        if (s.front && mat.emissive()) {
            double wgt = st.prev_delta ? 1.0
                                       : power_heuristic(st.prev_pdf,
                                                         lights.emitter_pdf(s.solid, ray.time, st.prev_p, s.p, s.ng));
            L += tp * mat.emission * wgt;
            if (RT_RECORDING(ln.rec)) ln.rec->term(TermKind::Emission, tp * mat.emission * wgt, wgt);
        }
        if (ln.scratch.last) return;
        if (media) {
            // An index-matched boundary is no vertex: the ray goes on (Mitsuba's null BSDF),
            // at any depth, into or out of the solid's medium.
            if (mat.null_boundary()) return cross_boundary(ln, v);
            if (st.depth + 1 >= settings.max_depth) return;
        }

        // The media on either side, for a dielectric (as in the Whitted integrator).
        double eta_i = 1.0, eta_t = 1.0;
        // (Built only at a transparent surface: copying a stack for every vertex, and
        // again into the next state, was a twentieth of the render.)
        const bool crossing = mat.transparent();
        MediumStack after;
        if (crossing) after = cross_interface(scene, st.media, s, mat, eta_i, eta_t);
        const Vec3 wo = -ray.d;
        Bsdf bsdf(mat, v.kd, v.ns, s.ng, wo, eta_i, eta_t, true);
        const float(*u)[kChunk] = ln.scratch.u;
        const float light_u1 = u[kVertex.light][i], light_u2 = u[kVertex.light + 1][i];
        const float pick = u[kVertex.pick][i], roulette = u[kVertex.roulette][i];
        const float bsdf_u1 = u[kVertex.bsdf][i], bsdf_u2 = u[kVertex.bsdf + 1][i], lobe = u[kVertex.lobe][i];
        const double eps = surface_epsilon(s.p, v.hit.t);

        // Next-event estimation: one light, weighed against the BSDF's own sampling.
        LightSample ls;
        if (bsdf.continuous() && lights.sample(s.p, ray.time, pick, light_u1, light_u2, ls)) {
            double pdf_bsdf;
            Vec3 f = bsdf.eval(ls.dir, pdf_bsdf);
            if (max_component(f) > 0) {
                double wgt = ls.pdf > 0 && !caustics ? power_heuristic(ls.pdf, pdf_bsdf) : 1.0;
                Vec3 c = tp * f * ls.li * wgt;
                if (max_component(c) > 0) {
                    // The shadow ray leaves from off the surface (aim_shadow_ray).
                    const Vec3 o = s.p + s.ng * (dot(ls.dir, s.ng) > 0 ? eps : -eps);
                    Vec3 dir;
                    double tmax;
                    aim_shadow_ray(s.p, o, ls.dir, ls.dist, dir, tmax);
                    if (tmax > 0) {
                        ln.shadow_ray(o, dir, tmax, ray.time, {st.sample, c}, st.media);
                        if (RT_RECORDING(ln.rec)) {
                            const LightSampler::Picked which = lights.picked(pick);
                            RecordedShadow& x = ln.rec->shadow((LightKind)which.kind, which.index);
                            x.contribution = c, x.light_pdf = ls.pdf, x.bsdf_pdf = pdf_bsdf, x.weight = wgt;
                        }
                    }
                }
            } else if (RT_RECORDING(ln.rec)) {
                const LightSampler::Picked which = lights.picked(pick);
                ln.rec->behind((LightKind)which.kind, which.index, ls.dir);  // the BSDF gives it nothing
            }
        }

        if (caustics && bsdf.continuous()) {
            const Vec3 c =
                tp * caustic_estimate(*caustics, bsdf, s.p, v.ns, settings.photon_k, photon_r2, ln.scratch.nearest);
            L += c;
            if (RT_RECORDING(ln.rec)) ln.rec->term(TermKind::Caustic, c);
        }

        // Continue the path by sampling the BSDF (with a caustic map, only through mirrors
        // and glass: the map and the light sample stand for the rest).
        BsdfSample bs;
        if (!bsdf.sample(lobe, bsdf_u1, bsdf_u2, bs) || (caustics && !bs.delta)) return;
        Vec3 next = tp * bs.weight;
        double eta_scale = st.eta_scale;
        if (bs.transmitted) eta_scale /= bsdf.radiance_scale();
        // Russian roulette: a path continues with probability q (its throughput,
        // refraction's scaling undone, at most 0.95) and is weighted by 1/q.
        double survive = 1.0;
        if (st.depth + 1 >= settings.rr_depth) {
            double q = std::min(0.95, max_component(next) * eta_scale);
            if (!(roulette < q)) return;
            next = next / q;
            survive = q;
        }
        if (!(max_component(next) > 0)) return;
        Vec3 o = s.p + s.ng * (bs.transmitted ? -eps : eps);
        Ray& nr = ln.next_rays.push();
        nr.o = o, nr.d = bs.wi, nr.tmax = INFINITY, nr.time = ray.time;
        State& nx = ln.next_state.push();  // field by field: no temporary to copy
        nx.throughput = next;
        nx.prev_p = s.p;
        nx.prev_pdf = bs.pdf;
        nx.cone_width = v.cone;
        nx.eta_scale = eta_scale;
        nx.media = crossing && bs.transmitted ? after : st.media;
        nx.sample = st.sample;
        nx.hash = st.hash;
        nx.prev_delta = bs.delta;
        nx.depth = (uint16_t)(st.depth + 1);
        nx.crossed = 0;
        if (RT_RECORDING(ln.rec)) {
            RecordedRay& x = ln.rec->spawn(RayKind::Bounce);
            x.bsdf_weight = bs.weight, x.pdf = bs.pdf, x.roulette = survive, x.delta = bs.delta;
            x.transmitted = bs.transmitted;
        }
    }

    // In a volumetric scene the shadow ray's transmittance is the media's along it.
    void unblocked(Lane<PathKernel>& ln, size_t k, const Vec3* transmittance) {
        Vec3 c = ln.shadow[k].contribution;
        if (transmittance) c *= transmittance[k];
        ln.cam.L[ln.shadow[k].sample] += c;
        if (RT_RECORDING(ln.rec)) ln.rec->term(TermKind::LightSample, c);
    }

    // Through an index-matched boundary (push_crossing, integrators/common.h), recorded as
    // a bounce that keeps the throughput.
    void cross_boundary(Lane<PathKernel>& ln, const Vertex<State>& v) {
        if (push_crossing(scene, ln, v) && RT_RECORDING(ln.rec)) {
            RecordedRay& x = ln.rec->spawn(RayKind::Bounce);
            x.bsdf_weight = {1, 1, 1}, x.pdf = 0, x.roulette = 1, x.delta = true, x.transmitted = true;
        }
    }

    // The ray `ray` (stream place i) travels through medium m to its hit h (or to infinity):
    // free-flight sampling (media/medium.h; delta tracking through a density grid,
    // media/tracking.h). Passing through, tp takes the transmittance weight and the
    // driver goes on to the hit or miss. Scattering, this is a path vertex
    // like a surface's (it counts toward max_depth): a light sample weighed against the
    // phase function's (power heuristic), and the path continues in a direction drawn from
    // the Henyey-Greenstein phase function, from the vertex's own sampler values.
    bool medium(Lane<PathKernel>& ln, const Ray& ray, const Hit& h, const State& st, const Medium& m, Vec3& tp,
                size_t i) {
        const float(*u)[kChunk] = ln.scratch.u;
        double t;
        Vec3 w;
        const double tmax = h.hit() ? (double)h.t : INFINITY;
        PlacedGrid g;
        bool scattered;
        if (scene.placed_grid(m, st.media.top_solid(), g)) {
            // A density grid: delta tracking (media/tracking.h), its numbers seeded by the
            // path's hash, its depth and the ray.
            TrackRng rng(hash3(st.hash, (uint32_t)st.depth * 131u + st.crossed, ray_seed(ray.o, ray.d, 0)));
            scattered = delta_track(m, g, ray.o, ray.d, tmax, tp, rng, t, w);
        } else {
            scattered = sample_free_flight(m, tp, tmax, u[kVertex.distance][i], t, w);
        }
        tp *= w;
        if (!scattered) return false;
        if (st.depth + 1 >= settings.max_depth || !(max_component(tp) > 0)) return true;
        const Vec3 p = ray.o + ray.d * t;
        if (RT_RECORDING(ln.rec)) ln.rec->scattered_at(t, p);
        LightSample ls;
        const float pick = u[kVertex.pick][i];
        if (lights.sample(p, ray.time, pick, u[kVertex.light][i], u[kVertex.light + 1][i], ls)) {
            const double f = hg_phase(dot(ray.d, ls.dir), m.g);
            const double wgt = ls.pdf > 0 ? power_heuristic(ls.pdf, f) : 1.0;
            const Vec3 c = tp * ls.li * (f * wgt);
            if (max_component(c) > 0) {
                Vec3 dir;
                double tmax;
                aim_shadow_ray(p, p, ls.dir, ls.dist, dir, tmax);
                if (tmax > 0) {
                    ln.shadow_ray(p, dir, tmax, ray.time, {st.sample, c}, st.media);
                    if (RT_RECORDING(ln.rec)) {
                        const LightSampler::Picked which = lights.picked(pick);
                        RecordedShadow& x = ln.rec->shadow((LightKind)which.kind, which.index);
                        x.contribution = c, x.light_pdf = ls.pdf, x.bsdf_pdf = f, x.weight = wgt;
                    }
                }
            }
        }
        const Vec3 wi = hg_sample(ray.d, m.g, u[kVertex.bsdf][i], u[kVertex.bsdf + 1][i]);
        Vec3 next = tp;  // the phase function's f / pdf is 1
        double survive = 1;
        if (st.depth + 1 >= settings.rr_depth) {
            const double q = std::min(0.95, max_component(next) * st.eta_scale);
            if (!(u[kVertex.roulette][i] < q)) return true;
            next = next / q;
            survive = q;
        }
        Ray& nr = ln.next_rays.push();
        nr.o = p, nr.d = wi, nr.tmax = INFINITY, nr.time = ray.time;
        State& nx = ln.next_state.push();
        nx = st;
        nx.throughput = next;
        nx.prev_p = p;
        nx.prev_pdf = hg_phase(dot(ray.d, wi), m.g);
        nx.cone_width = st.cone_width + spread * t;
        nx.prev_delta = false;
        nx.depth = (uint16_t)(st.depth + 1);
        nx.crossed = 0;
        if (RT_RECORDING(ln.rec)) {
            RecordedRay& x = ln.rec->spawn(RayKind::Bounce);
            x.bsdf_weight = {1, 1, 1}, x.pdf = nx.prev_pdf, x.roulette = survive, x.delta = false;
        }
        return true;
    }
    // A sample that went non-finite (a degenerate surface record, say) would spoil its
    // pixel for good: it counts as black instead, as in pbrt.
    void finish(Lane<PathKernel>& ln) {
        for (size_t i = 0; i < ln.n; ++i)
            if (!std::isfinite(ln.cam.L[i].x + ln.cam.L[i].y + ln.cam.L[i].z)) ln.cam.L[i] = {0, 0, 0};
    }
};

}  // namespace

RayCounts render_path(const Scene& scene, const Camera& camera, const SampleBatch& samples,
                      const PathSettings& settings, const SampleOutputs& out) {
    PathKernel kernel(scene, camera, settings);
    return render_samples(scene, camera, samples, kernel, settings.threads, out);
}

}  // namespace rt
