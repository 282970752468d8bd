#include "integrators/photon.h"

#include <algorithm>

#include "integrators/common.h"
#include "lights/light_sampler.h"
#include "parallel.h"
#include "sampling/sampler.h"
#include "shading/bsdf.h"

namespace rt {

namespace {

constexpr size_t kPhotonChunk = 1024;

// What one light sends: its flux (RGB) and how it emits.
struct Emitter {
    bool point;
    int32_t index;  // into scene.lights or the area lights
    Vec3 flux;
};

struct Flight {
    Vec3 power;
    MediumStack media;
    bool specular = false;  // has bounced off a mirror or through glass since the light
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
    const size_t chunks = (size_t)((count + kPhotonChunk - 1) / kPhotonChunk);
    std::vector<std::vector<Photon>> stored(chunks);
    RTCScene rtc = scene.handle();
    const uint32_t seed = mix32(settings.seed ^ 0x70686f74u);  // photons' own stream ("phot")
    parallel_for(chunks, settings.threads, [&](size_t chunk, int) {
        uint64_t begin = (uint64_t)chunk * kPhotonChunk, n = std::min<uint64_t>(kPhotonChunk, count - begin);
        auto u = [&](uint64_t photon, uint32_t dim) {
            return (double)random_value(seed, (uint32_t)photon, (uint32_t)(photon >> 32), dim);
        };
        std::vector<Ray> rays, next_rays;
        std::vector<Flight> flights, next_flights;
        std::vector<uint64_t> ids, next_ids;
        std::vector<Hit> hits;
        for (uint64_t k = 0; k < n; ++k) {
            uint64_t id = begin + k;
            size_t e = (size_t)(std::upper_bound(cdf.begin(), cdf.end(), u(id, 0)) - cdf.begin());
            e = std::min(e, emitters.size() - 1);
            double pick = cdf[e] - (e ? cdf[e - 1] : 0.0);
            if (!(pick > 0)) continue;
            const Emitter& em = emitters[e];
            Ray r;
            if (em.point) {
                r.o = scene.lights[em.index].position;
                double z = 1.0 - 2.0 * u(id, 3), s = std::sqrt(std::max(0.0, 1.0 - z * z)), phi = 2.0 * M_PI * u(id, 4);
                r.d = {s * std::cos(phi), s * std::sin(phi), z};
            } else {
                Vec3 y, nrm;
                double a;
                if (!sample_area_point(area[em.index], u(id, 1), u(id, 2), y, nrm, a)) continue;
                r.d = cosine_direction(nrm, u(id, 3), u(id, 4));
                r.o = y + nrm * surface_epsilon(y, 0.0);
            }
            r.tmax = INFINITY;
            rays.push_back(r);
            flights.push_back({em.flux / (pick * (double)count), {}, false});
            ids.push_back(id);
        }
        std::vector<Photon>& keep = stored[chunk];
        // Segment s of a photon path (1 from the light); a photon stored after s segments
        // makes camera paths of s + 1.
        for (int s = 1; !rays.empty() && s + 1 <= settings.max_depth; ++s) {
            hits.resize(rays.size());
            intersect_stream(rtc, rays.data(), rays.size(), hits.data(), false);
            next_rays.clear(), next_flights.clear(), next_ids.clear();
            for (size_t i = 0; i < rays.size(); ++i) {
                const Hit& h = hits[i];
                if (!h.hit()) continue;
                const Ray& ray = rays[i];
                Flight f = flights[i];
                int32_t inside = f.media.top();
                if (inside >= 0) f.power *= beer_lambert(scene.materials[inside].absorption, h.t);
                SurfaceHit sh = scene.surface(ray, h, false);
                const Material& mat = scene.materials[sh.material];
                Vec3 kd, ns;
                textured_surface(scene, mat, sh, ray.d, 0.0, kd, ns);
                double eta_i = 1.0, eta_t = 1.0;
                MediumStack after =
                    mat.transparent() ? cross_interface(scene, f.media, sh, mat, eta_i, eta_t) : f.media;
                Bsdf bsdf(mat, kd, ns, sh.ng, -ray.d, eta_i, eta_t, false);
                if (f.specular && bsdf.continuous()) keep.push_back({sh.p, f.power, -ray.d});
                if (s + 2 > settings.max_depth) continue;  // a further bounce makes paths too long
                const uint32_t dim = 5 + 3 * (uint32_t)(s - 1);
                BsdfSample bs;
                if (!bsdf.sample(u(ids[i], dim), u(ids[i], dim + 1), u(ids[i], dim + 2), bs) || !bs.delta) continue;
                f.power *= bs.weight;
                if (!(max_component(f.power) > 0)) continue;
                f.specular = true;
                if (bs.transmitted) f.media = after;
                double eps = surface_epsilon(sh.p, h.t);
                next_rays.push_back({sh.p + sh.ng * (bs.transmitted ? -eps : eps), bs.wi, INFINITY, ray.time});
                next_flights.push_back(f);
                next_ids.push_back(ids[i]);
            }
            std::swap(rays, next_rays);
            std::swap(flights, next_flights);
            std::swap(ids, next_ids);
        }
    });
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
