#include "integrators/photon.h"

#include <algorithm>

#include "integrators/driver.h"
#include "lights/light_sampler.h"
#include "parallel.h"
#include "sampling/dimensions.h"
#include "sampling/sampler.h"
#include "shading/bsdf.h"

namespace rt {

namespace {

// What one light sends: its flux (RGB) and how it emits.
struct Emitter {
    bool point;
    int32_t index;  // into scene.lights or the area lights
    Vec3 flux;
};

// A photon's dimensions as it leaves its light; each bounce then takes a lobe pick and a pair.
struct EmissionDims {
    uint32_t pick, point, direction, count;
};
constexpr EmissionDims emission_layout() {
    Dims d(0);
    EmissionDims e{};
    e.pick = d.next_1d();
    e.point = d.next_2d();  // on an area light
    e.direction = d.next_2d();
    e.count = d.first();
    return e;
}
constexpr EmissionDims kEmission = emission_layout();

// The photon pass as a kernel of the wavefront driver (integrators/driver.h): chunks of
// photons leave the lights; at a hit a photon is stored if it has come through a mirror or
// glass, and continues only through them.
struct Photons {
    static constexpr size_t kChunk = 1024;
    static constexpr bool kCamera = false, kCoherentPrimary = false;
    struct State {
        Vec3 throughput;  // the photon's power
        MediumStack media;
        double cone_width = 0;  // (no ray cones: photons filter nothing)
        uint64_t id;
        Dims dims{0};           // its next sampler dimension
        bool specular = false;  // has bounced off a mirror or through glass since the light
    };
    struct Shadow {};
    struct Scratch {};

    const Scene& scene;
    const std::vector<AreaLight>& area;
    const PhotonSettings& settings;
    const std::vector<Emitter>& emitters;
    const std::vector<double>& cdf;
    std::vector<std::vector<Photon>>& stored;  // a chunk's photons, chunks in order
    uint32_t seed;
    double spread = 0;
    bool transparent_shadows = false;

    double u(uint64_t photon, uint32_t dim) const {
        return (double)random_value(seed, (uint32_t)photon, (uint32_t)(photon >> 32), dim);
    }
    size_t next_capacity(size_t m, int) const { return m; }
    size_t shadow_capacity(size_t) const { return 0; }
    void bounce(Lane<Photons>&, size_t, int) {}
    void miss(Lane<Photons>&, const Ray&, const State&, const Vec3&, int) {}
    void unblocked(Lane<Photons>&, size_t, const Vec3*) {}
    void finish(Lane<Photons>&) {}

    void start(Lane<Photons>& ln) {
        const uint64_t count = settings.photons;
        const uint64_t begin = (uint64_t)ln.chunk * kChunk, n = std::min<uint64_t>(kChunk, count - begin);
        // Segment s of a photon path (1 from the light) makes camera paths of s + 1.
        if (settings.max_depth < 2) return;
        for (uint64_t k = 0; k < n; ++k) {
            uint64_t id = begin + k;
            size_t e = (size_t)(std::upper_bound(cdf.begin(), cdf.end(), u(id, kEmission.pick)) - cdf.begin());
            e = std::min(e, emitters.size() - 1);
            double pick = cdf[e] - (e ? cdf[e - 1] : 0.0);
            if (!(pick > 0)) continue;
            const Emitter& em = emitters[e];
            const uint32_t d = kEmission.direction;
            Ray r;
            if (em.point) {
                r.o = scene.lights[em.index].position;
                double z = 1.0 - 2.0 * u(id, d), s = std::sqrt(std::max(0.0, 1.0 - z * z)),
                       phi = 2.0 * M_PI * u(id, d + 1);
                r.d = {s * std::cos(phi), s * std::sin(phi), z};
            } else {
                Vec3 y, nrm;
                double a;
                if (!sample_area_point(area[em.index], u(id, kEmission.point), u(id, kEmission.point + 1), y, nrm, a))
                    continue;
                r.d = cosine_direction(nrm, u(id, d), u(id, d + 1));
                r.o = y + nrm * surface_epsilon(y, 0.0);
            }
            r.tmax = INFINITY;
            ln.rays.push() = r;
            State& st = ln.state.push();
            st = {em.flux / (pick * (double)count), {}, 0.0, id, Dims(kEmission.count), false};
        }
    }

    void hit(Lane<Photons>& ln, const Vertex<State>& v) {
        const SurfaceHit& sh = v.s;
        const Material& mat = v.mat;
        const State& f = v.st;
        double eta_i = 1.0, eta_t = 1.0;
        MediumStack after = mat.transparent() ? cross_interface(scene, f.media, sh, mat, eta_i, eta_t) : f.media;
        Bsdf bsdf(mat, v.kd, v.ns, sh.ng, -v.ray.d, eta_i, eta_t, false);
        if (f.specular && bsdf.continuous()) stored[ln.chunk].push_back({sh.p, v.tp, -v.ray.d});
        const int s = v.depth + 1;               // the segment just travelled
        if (s + 2 > settings.max_depth) return;  // a further bounce makes paths too long
        Dims dims = f.dims;
        const uint32_t lobe = dims.next_1d(), dir = dims.next_2d();
        BsdfSample bs;
        if (!bsdf.sample(u(f.id, lobe), u(f.id, dir), u(f.id, dir + 1), bs) || !bs.delta) return;
        Vec3 power = v.tp * bs.weight;
        if (!(max_component(power) > 0)) return;
        double eps = surface_epsilon(sh.p, v.hit.t);
        set_ray(ln.next_rays.push(), sh.p + sh.ng * (bs.transmitted ? -eps : eps), bs.wi, INFINITY, v.ray.time);
        ln.next_state.push() = {power, bs.transmitted ? after : f.media, 0.0, f.id, dims, true};
    }
};

}  // namespace

std::shared_ptr<CausticMap> trace_caustic_photons(const Scene& scene, const std::vector<AreaLight>& area,
                                                  const PhotonSettings& settings) {
    auto out = std::make_shared<CausticMap>();
    std::vector<Emitter> emitters;
    std::vector<double> cdf;
    double total = 0;
    for (size_t i = 0; i < scene.lights.size(); ++i)
        emitters.push_back({true, (int32_t)i, point_light_flux(scene.lights[i])});
    for (size_t i = 0; i < area.size(); ++i)
        emitters.push_back({false, (int32_t)i, area_light_flux(area[i], scene.materials)});
    for (const Emitter& e : emitters) cdf.push_back(total += std::max(0.0, mean(e.flux)));
    if (!(total > 0) || settings.photons == 0) return out;
    for (double& c : cdf) c /= total;
    cdf.back() = 1.0;

    const uint64_t count = settings.photons;
    out->emitted = count;
    const size_t chunks = (size_t)((count + Photons::kChunk - 1) / Photons::kChunk);
    std::vector<std::vector<Photon>> stored(chunks);
    const uint32_t seed = mix32(settings.seed ^ 0x70686f74u);  // photons' own stream ("phot")
    Photons kernel{scene, area, settings, emitters, cdf, stored, seed};
    run_wavefront(scene, kernel, chunks, settings.threads);
    std::vector<Photon> all;
    size_t total_stored = 0;
    for (const auto& v : stored) total_stored += v.size();
    all.reserve(total_stored);
    for (auto& v : stored) all.insert(all.end(), v.begin(), v.end());
    // The search radius: the caustic estimate takes the k nearest photons, but none farther
    // than this, so a point far from every caustic costs a short search and gets nothing
    // rather than a smear of distant photons. A fiftieth of the stored photons' extent.
    if (!all.empty()) {
        Vec3 lo = all[0].p, hi = all[0].p;
        for (const Photon& p : all) {
            lo = {std::min(lo.x, p.p.x), std::min(lo.y, p.p.y), std::min(lo.z, p.p.z)};
            hi = {std::max(hi.x, p.p.x), std::max(hi.y, p.p.y), std::max(hi.z, p.p.z)};
        }
        out->radius = length(hi - lo) / 50.0;
    }
    out->map.build(std::move(all));
    return out;
}

}  // namespace rt
