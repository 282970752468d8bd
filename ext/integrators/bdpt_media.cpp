// BDPT's medium vertices (integrators/bdpt_media.h): free flight, scattering, index-matched
// boundaries and the media around the lights.
#include "integrators/bdpt_media.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

#include "integrators/bdpt_kernel.h"
#include "media/tracking.h"

namespace rt {

MediumStack media_at(const Scene& scene, const Vec3& p, double time) {
    struct Entry {
        int32_t solid, material;
    };
    std::vector<Entry> inside;     // solids left without entering them, innermost first
    std::vector<int32_t> entered;  // solids entered on the way, not yet left
    // A direction along no axis and no diagonal, so that the walk meets few edges.
    const Vec3 d = normalize(Vec3(0.3141, 0.8392, 0.4438));
    Ray r{p, d, INFINITY, (float)time};
    constexpr int kMaxSurfaces = 64;
    for (int k = 0; k < kMaxSurfaces; ++k) {
        Hit h;
        intersect_stream(scene.handle(), &r, 1, &h, false);
        if (!h.hit()) break;
        const SurfaceHit s = scene.surface(r, h, false);
        if (scene.materials[s.material].transparent()) {
            if (s.front) {
                entered.push_back(s.solid);
            } else {
                auto it = std::find(entered.rbegin(), entered.rend(), s.solid);
                if (it != entered.rend())
                    entered.erase(std::next(it).base());
                else
                    inside.push_back({s.solid, s.material});
            }
        }
        r.o = s.p + d * surface_epsilon(s.p, h.t);
    }
    MediumStack stack;
    for (auto it = inside.rbegin(); it != inside.rend(); ++it) stack.push(it->solid, it->material);
    return stack;
}

namespace bdpt_detail {

void BdptKernel::find_light_media() {
    light_media.assign(lights.count(), MediumStack{});
    for (size_t e = 0; e < lights.count(); ++e) {
        Vec3 p;
        if (lights.kind_of(e) == LightSampler::Point) {
            p = points[lights.index_of(e)].position;
        } else if (lights.kind_of(e) == LightSampler::Sky) {
            continue;
        } else {
            // An area light's middle, just off its emitting side (a light that straddles a
            // medium's boundary starts all its subpaths in the media there).
            const AreaLight& a = area[lights.index_of(e)];
            Vec3 y, n;
            double a_area;
            if (!sample_area_point(a, 0.5, 0.5, y, n, a_area)) continue;
            p = y + n * surface_epsilon(y, 0.0);
        }
        light_media[e] = media_at(scene, p, 0.0);
    }
}

// Through an index-matched boundary, as the path tracer (integrators/common.h).
void BdptKernel::cross_boundary(Lane<BdptKernel>& ln, const Vertex<State>& v) { push_crossing(scene, ln, v); }

// The ray's free flight through m to its hit (or to infinity), from this bounce's distance
// value: passing, tp takes the transmittance weight and the driver goes on to the hit;
// scattering, the ray ends at a medium vertex.
bool BdptKernel::medium(Lane<BdptKernel>& ln, const Ray& ray, const Hit& h, const State& st, const Medium& m, Vec3& tp,
                        size_t) {
    const uint32_t i = st.sample;
    const uint32_t b = kStart.count + layout.count * (uint32_t)ln.scratch.depth;
    const float u = value(ln, i, b + (st.light ? layout.light_distance : layout.distance));
    const double tmax = h.hit() ? (double)h.t : INFINITY;
    double t;
    Vec3 w;
    bool scattered;
    PlacedGrid g;
    if (scene.placed_grid(m, st.media.top_solid(), g)) {
        // Delta tracking's numbers seeded by the distance value (so that under MLT they
        // are a function of the chain's state), the subpath, the crossings and the ray.
        uint32_t bits;
        std::memcpy(&bits, &u, sizeof bits);
        const uint32_t salt = (uint32_t)ln.scratch.depth * 131u + st.crossed + (st.light ? 0x10000u : 0u);
        TrackRng rng(hash3(bits, salt, ray_seed(ray.o, ray.d, 0)));
        scattered = delta_track(m, g, ray.o, ray.d, tmax, tp, rng, t, w);
    } else {
        scattered = sample_free_flight(m, tp, tmax, u, t, w);
    }
    tp *= w;
    if (!scattered) return false;
    if (max_component(tp) > 0) medium_vertex(ln, ray, st, t, tp, m.g);
    return true;
}

// The medium vertex at distance t along the ray: its joins to the other subpath (and for
// the camera's, the light sample s = 1; for the light's, light tracing t = 1), then the
// subpath goes on in a direction drawn from the phase function (f / pdf = 1).
void BdptKernel::medium_vertex(Lane<BdptKernel>& ln, const Ray& ray, const State& st, double t, const Vec3& tp_in,
                               double g) {
    const uint32_t i = st.sample;
    std::vector<PathVertex>& path = st.light ? ln.scratch.lit[i] : ln.scratch.cam[i];
    const int n = (int)path.size() + 1;  // t (or s) with this vertex
    if (n > settings.max_depth) return;  // nothing it joins fits in the path
    Vec3 tp = tp_in;
    PathVertex mv;
    mv.kind = VertexKind::Medium;
    mv.p = ray.o + ray.d * t;
    if (st.light && n == 2 && path[0].kind == VertexKind::PointLight)
        tp = tp * point_falloff(path[0], length(mv.p - path[0].p));
    mv.wo = -ray.d;
    mv.beta = tp;
    mv.g = g;
    mv.connectible = true;
    mv.pdf_fwd = st.pdf_dir > 0 ? to_area(st.pdf_dir, path.back(), mv) : 0.0;
    path.push_back(mv);
    push_media(ln, i, st.light, st.media, st.media);
    const double time = ray.time;
    const uint32_t b = kStart.count + layout.count * (uint32_t)ln.scratch.depth;
    uint32_t phase_dim, rr_dim;
    if (st.light) {
        if (pinhole && runs(ln, i, n, 1)) splat_to_camera(ln, i, time);
        const int cam = (int)ln.scratch.cam[i].size();
        for (int tc = 2; tc <= cam && n + tc - 1 <= settings.max_depth; ++tc)
            if (runs(ln, i, n, tc)) join(ln, i, tc, n, time);
        if (n + 1 > settings.max_depth) return;  // the next light vertex would join nothing
        phase_dim = b + layout.light_bsdf, rr_dim = b + layout.light_roulette;
    } else {
        if (runs(ln, i, 1, n))
            light_sample(ln, i, time, value(ln, i, b + layout.pick), value(ln, i, b + layout.light),
                         value(ln, i, b + layout.light + 1));
        const int lit = (int)ln.scratch.lit[i].size();
        for (int s = 2; s <= lit && s + n - 1 <= settings.max_depth; ++s)
            if (runs(ln, i, s, n)) join(ln, i, n, s, time);
        phase_dim = b + layout.bsdf, rr_dim = b + layout.roulette;
    }
    if (!goes_on(ln, i, st.light, n)) return;
    const Vec3 wi = hg_sample(ray.d, g, value(ln, i, phase_dim), value(ln, i, phase_dim + 1));
    Vec3 next = tp;
    if (roulette(ln, i) && n - 1 >= settings.rr_depth) {  // as extend's: the segments so far
        const double q = std::min(0.95, max_component(next) * st.rr_scale * st.eta_scale);
        if (!(value(ln, i, rr_dim) < q)) return;
        next = next / q;
    }
    if (!(max_component(next) > 0)) return;
    const double pdf = hg_phase(dot(ray.d, wi), g);
    // The reverse density: the phase function is symmetric, so the same pdf.
    path[path.size() - 2].pdf_rev = to_area(pdf, path.back(), path[path.size() - 2]);
    Ray& nr = ln.next_rays.push();
    nr.o = path.back().p, nr.d = wi, nr.tmax = INFINITY, nr.time = ray.time;
    State& nx = ln.next_state.push();
    nx = st;
    nx.throughput = next;
    nx.cone_width = st.cone_width + spread * t;
    nx.pdf_dir = pdf;
    nx.crossed = 0;
}

}  // namespace bdpt_detail

}  // namespace rt
