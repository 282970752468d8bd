// BDPT's kernel for the wavefront driver (integrators/driver.h; its methods in bdpt.cpp).
// Each camera sample's
// primary() queues two rays: the camera ray and the first ray of its light subpath, so both
// subpaths are traced in the same streams, a bounce at a time. A vertex, when it arrives,
// is joined to every vertex of the other subpath that is already there (the camera ray of a
// sample comes before its light ray in the stream, so each pair is joined once), by a
// shadow ray whose contribution is known, MIS weight included, before it is traced.
#pragma once
#include "integrators/bdpt.h"

#include <algorithm>
#include <cmath>

#include "integrators/bdpt_media.h"
#include "integrators/bdpt_mis.h"
#include "integrators/driver.h"
#include "lights/light_sampler.h"
#include "sampling/dimensions.h"
#include "shading/bsdf.h"

namespace rt {

namespace bdpt_detail {

// Dimensions of a sample past the camera's: the light subpath's start, then for each
// bounce the camera vertex's and the light vertex's values.
struct StartDims {
    uint32_t position, direction, pick, strategy, count;  // strategy: MLT's pick of one (mlt.cpp)
};
constexpr StartDims start_layout() {
    Dims d(kCameraDims);
    StartDims s{};
    s.position = d.next_2d();
    s.direction = d.next_2d();
    s.pick = d.next_1d();
    s.strategy = d.next_1d();  // read only by MLT: BDPT's samples keep their values
    d.skip(2);
    s.count = d.first();
    return s;
}
constexpr StartDims kStart = start_layout();
struct BounceDims {
    uint32_t light, bsdf, pick, lobe, roulette, light_bsdf, light_lobe, light_roulette, count;
    // In a volumetric scene (Scene::volumetric) only: the free-flight distance of the
    // camera's and the light's ray that ends at this bounce (bdpt_media.cpp).
    uint32_t distance = 0, light_distance = 0;
};
constexpr BounceDims bounce_layout(bool media = false) {
    Dims d(0);
    BounceDims b{};
    b.light = d.next_2d();  // camera vertex: the light sample (s = 1)
    b.bsdf = d.next_2d();
    b.pick = d.next_1d();
    b.lobe = d.next_1d();
    b.roulette = d.next_1d();
    if (media)
        b.distance = d.next_1d();
    else
        d.skip(1);
    b.light_bsdf = d.next_2d();  // light vertex
    b.light_lobe = d.next_1d();
    b.light_roulette = d.next_1d();
    if (media) {  // a third Sobol group, for the light's distance: other scenes keep their values
        b.light_distance = d.next_1d();
        d.skip(3);
    }
    b.count = d.first();
    return b;
}
constexpr BounceDims kBounce = bounce_layout();
constexpr BounceDims kMediaBounce = bounce_layout(true);
static_assert(kStart.count % 4 == 0 && kBounce.count % 4 == 0 && kMediaBounce.count % 4 == 0, "whole Sobol groups");

// The sampler's own values for the light's start and the first bounce (stratified: they
// matter most), hashed values after, as in the path tracer.
constexpr uint32_t sampled_dims(const BounceDims& b) { return kStart.count + b.count; }

// One connection strategy: s light vertices, t camera vertices (s < 0: every strategy).
struct Strategy {
    int s = -1, t = -1;
};

// Where a sample's values come from instead of the sampler (MLT's Markov chains,
// integrators/mlt.h): every dimension past the camera's, by the sample's index in its
// batch, and where its light-tracing splats (t = 1) go. strategy(): the one strategy the
// sample asks for (pbrt-v4's MLTIntegrator::L): a camera subpath of exactly t vertices and
// a light subpath of exactly s, traced without Russian roulette and joined by (s, t)
// alone, with its MIS weight; s < 0 (the default, and plain BDPT): every strategy.
struct SampleSource {
    virtual float value(size_t sample, uint32_t dim) = 0;
    virtual void splat(size_t sample, float x, float y, const Vec3& c) = 0;
    virtual Strategy strategy(size_t) { return {}; }
    // A hint: the sample's values of dimensions first .. last are about to be read.
    virtual void prefetch(size_t, uint32_t, uint32_t) {}
    virtual ~SampleSource() = default;
};

struct BdptKernel {
    static constexpr size_t kChunk = 256;
    static constexpr bool kCamera = true, kCoherentPrimary = false;
    static constexpr size_t kRaysPerItem = 2;    // the camera ray and the light subpath's
    static constexpr bool kSamplesMedia = true;  // medium() (bdpt_media.cpp), in volumetric scenes

    struct State {
        Vec3 throughput;
        MediumStack media;
        double cone_width;
        double pdf_dir;    // solid-angle density of the ray's direction (0: a delta lobe)
        double rr_scale;   // 1 / the subpath's starting throughput, for the roulette
        double eta_scale;  // undoes refraction's radiance scaling for the roulette
        uint32_t sample;
        bool light;       // a light subpath's ray
        uint8_t crossed;  // index-matched boundaries crossed since the last vertex (bdpt_media.cpp)
    };
    struct Shadow {
        uint32_t sample;
        Vec3 contribution;
        float x, y;  // t = 1: the film position it is splatted at
        bool splat;
    };
    struct Scratch {
        std::vector<PathVertex> cam[kChunk], lit[kChunk];
        // In a volumetric scene, the media on either side of each vertex (bdpt_media.h).
        std::vector<VertexMedia> cam_media[kChunk], lit_media[kChunk];
        uint32_t hash[kChunk];
        Strategy fixed[kChunk];  // the strategy each sample asks for (SampleSource::strategy)
        int depth = 0;           // the bounce being shaded
        // The Sobol sampler's values of dimensions kCameraDims .. sampled - 1 of the
        // chunk's samples (draw_sampled), and the chunk they are for (+ 1; 0: none yet).
        float u[sampled_dims(kMediaBounce) - kCameraDims][kChunk];
        size_t drawn = 0;
    };

    const Scene& scene;
    const BdptSettings& settings;
    const Camera& camera;
    std::vector<PointLight> points;  // the scene's, spherical ones as points at their centres
    LightSampler lights;
    const std::vector<AreaLight>& area;
    std::vector<double> light_cdf;  // light subpaths' pick: every light but the background
    double sky_share = 0;           // the background's share of the light sampler's picks
    const Background& sky;
    double spread;
    bool transparent_shadows = false;
    bool pinhole;
    // Some material has a lobe besides the diffuse one, so a BSDF sample's lobe value can
    // matter: otherwise it is never read (Bsdf::sample ignores it), which saves MLT's
    // chains a value a bounce.
    bool lobe_values = false;
    double image_area;  // of the image plane at distance 1 (pinhole)
    double pixels;      // in the whole image
    std::vector<std::vector<FilmSplat>>* splats;
    SampleSource* source = nullptr;  // null: the sampler's values
    // Media (bdpt_media.cpp): the scene is volumetric (rays sample media, index-matched
    // boundaries are no vertices), the dimensions a bounce takes, and the media around each
    // light a light subpath starts in (LightSampler's entries).
    bool volumetric;
    BounceDims layout;
    uint32_t sampled;  // sampled_dims(layout)
    std::vector<MediumStack> light_media;

    BdptKernel(const Scene& sc, const Camera& cam, const BdptSettings& st, std::vector<std::vector<FilmSplat>>* sp)
        : scene(sc),
          settings(st),
          camera(cam),
          points(with_point_lights(sc.lights)),
          lights(points, lights_or_none(st.area_lights), sc.materials, st.background),
          area(lights_or_none(st.area_lights)),
          sky(st.background),
          spread(cone_spread(cam, st.texture_filtering)),
          pinhole(cam.type == LensType::Pinhole),
          image_area(4.0 * cam.tan_half_fovy * cam.tan_half_fovy * (cam.width / cam.height)),
          pixels(cam.width * cam.height),
          splats(sp),
          volumetric(sc.volumetric()),
          layout(volumetric ? kMediaBounce : kBounce),
          sampled(sampled_dims(layout)) {
        double total = 0;
        for (size_t i = 0; i < lights.count(); ++i) {
            if (lights.kind_of(i) == LightSampler::Sky) sky_share = lights.pick_of(i);
            total += lights.kind_of(i) == LightSampler::Sky ? 0.0 : lights.pick_of(i);
            light_cdf.push_back(total);
        }
        if (volumetric) find_light_media();
        auto positive = [](const Vec3& c) { return c.x > 0 || c.y > 0 || c.z > 0; };
        for (const Material& m : sc.materials)
            lobe_values = lobe_values || positive(m.ks) || positive(m.reflect) || positive(m.transmit);
    }
    static std::vector<PointLight> with_point_lights(std::vector<PointLight> p) {
        for (PointLight& l : p) l.radius = 0;
        return p;
    }

    // A classic point light's falloff 1 / (c0 + c1 d + c2 d^2) at distance d from its first
    // light vertex, in place of the 1 / d^2 that the density per unit area already holds.
    double point_falloff(const PathVertex& light, double d) const {
        return points[lights.index_of(light.light)].attenuation(d) * d * d;
    }
    // A light subpath's chance of starting at light entry e.
    double start_pick(int32_t e) const {
        if (e < 0 || lights.kind_of(e) == LightSampler::Sky) return 0;
        double rest = 1.0 - sky_share;
        return rest > 0 ? lights.pick_of(e) / rest : 0.0;
    }
    const AreaLight& area_at(int32_t e, double time, AreaLight& moved_light) const {
        const AreaLight& a = area[lights.index_of(e)];
        if (!a.motion) return a;
        moved_light = moved(a, time);
        return moved_light;
    }

    float value(Lane<BdptKernel>& ln, uint32_t i, uint32_t dim) const {
        if (source) return source->value(ln.begin + i, dim);
        if (dim < sampled) {
            if (settings.sampler == SamplerKind::Sobol) return ln.scratch.u[dim - kCameraDims][i];
            return sample_value(settings.sampler, settings.seed, ln.cam.pixel(i), ln.cam.index(i), dim);
        }
        return random_value_of(ln.scratch.hash[i], dim);
    }
    // The Sobol values of the chunk's samples (sobol_value's bit for bit), all at once in
    // loops the compiler vectorises (sobol_group_block), as the path tracer draws its first
    // vertex's: one value at a time, each made its group's hashes again (14 a sample).
    void draw_sampled(Lane<BdptKernel>& ln) const {
        static_assert(kCameraDims % 4 == 0, "whole Sobol groups");
        if (source || settings.sampler != SamplerKind::Sobol) return;
        for (size_t b = 0; b < ln.n; b += kSobolBlock) {
            uint32_t pixel[kSobolBlock], index[kSobolBlock];
            const size_t c = std::min(kSobolBlock, ln.n - b);
            for (size_t k = 0; k < c; ++k) pixel[k] = ln.cam.pixel(b + k), index[k] = ln.cam.index(b + k);
            for (uint32_t g = 0; g < (sampled - kCameraDims) / 4; ++g)
                sobol_group_block(settings.seed, pixel, index, c, kCameraDims / 4 + g, &ln.scratch.u[4 * g][b], kChunk);
        }
    }

    // Whether sample i adds strategy (s, t): every strategy, or its fixed one alone.
    bool runs(const Lane<BdptKernel>& ln, uint32_t i, int s, int t) const {
        const Strategy& f = ln.scratch.fixed[i];
        return f.s < 0 || (f.s == s && f.t == t);
    }
    // Whether sample i's camera (or light) subpath of n vertices goes on: to max_depth by
    // Russian roulette, or to exactly its fixed strategy's length.
    bool goes_on(const Lane<BdptKernel>& ln, uint32_t i, bool light, int n) const {
        const Strategy& f = ln.scratch.fixed[i];
        return f.s < 0 || n < (light ? f.s : f.t);
    }
    bool roulette(const Lane<BdptKernel>& ln, uint32_t i) const { return ln.scratch.fixed[i].s < 0; }

    template <class T>
    static T& grow_push(Stream<T>& s) {
        if (s.size == s.items.size()) s.items.resize(std::max<size_t>(64, 2 * s.items.size()));
        return s.push();
    }
    // A shadow ray from `from` to `to` (normals 0: a point or medium vertex); in a volumetric
    // scene it starts in `media` (media_toward).
    void shadow(Lane<BdptKernel>& ln, const Vec3& from, const Vec3& n_from, const Vec3& to, const Vec3& n_to,
                double time, const Shadow& q, const MediumStack* media) const {
        Vec3 d = to - from;
        double len = length(d);
        if (!(len > 0)) return;
        d = d / len;
        Vec3 o = from, y = to;
        if (max_abs(n_from) > 0) o = from + n_from * (dot(d, n_from) > 0 ? 1.0 : -1.0) * surface_epsilon(from, len);
        if (max_abs(n_to) > 0) y = to + n_to * (dot(d, n_to) < 0 ? 1.0 : -1.0) * surface_epsilon(to, len);
        Vec3 dir = y - o;
        double tmax = length(dir);
        if (!(tmax > 0)) return;
        dir = dir / tmax;
        tmax -= surface_epsilon(to, len);
        if (!(tmax > 0)) return;
        set_ray(grow_push(ln.shadow_rays), o, dir, tmax, time);
        grow_push(ln.shadow) = q;
        if (ln.media_shadows) grow_push(ln.shadow_media) = *media;
    }

    bool camera_ray(const State& st) const { return !st.light; }
    size_t next_capacity(size_t m, int) const { return m; }
    size_t shadow_capacity(size_t m) const { return 4 * m; }
    // A sample source's values of this bounce's dimensions are asked for ahead, for every
    // ray at once (MLT's chains are far larger than the caches: each would miss alone).
    void bounce(Lane<BdptKernel>& ln, size_t m, int depth) {
        ln.scratch.depth = depth;
        if (!source) return;
        const uint32_t b = kStart.count + layout.count * (uint32_t)depth;
        for (size_t k = 0; k < m; ++k) {
            const State& st = ln.state[k];
            if (st.light)
                source->prefetch(ln.begin + st.sample, b + layout.light_bsdf, b + layout.count - 1);
            else
                source->prefetch(ln.begin + st.sample, b, b + layout.light_bsdf - 1);
        }
    }

    // The camera's density (solid angle) of the direction to x, and x's film position:
    // a pinhole's rays are spread uniformly over the image plane, 1 / (A cos^3).
    bool camera_pdf(const Vec3& x, double& pdf, float& fx, float& fy) const {
        Vec3 v = x - camera.eye;
        double z = dot(v, camera.forward);
        if (!(z > 0)) return false;
        double sx = dot(v, camera.right) / z, sy = dot(v, camera.up) / z;
        double aspect = camera.width / camera.height;
        double px = (sx / (camera.tan_half_fovy * aspect) + 1.0) * 0.5 * camera.width;
        double py = (1.0 - sy / camera.tan_half_fovy) * 0.5 * camera.height;
        if (!(px >= 0 && px < camera.width && py >= 0 && py < camera.height)) return false;
        double c = z / length(v);
        pdf = 1.0 / (image_area * c * c * c);
        fx = (float)px, fy = (float)py;
        return true;
    }

    void primary(Lane<BdptKernel>& ln, State& st, const Ray& r, uint32_t i) {
        if (ln.scratch.drawn != ln.chunk + 1) {  // the chunk's first sample: its values for all
            draw_sampled(ln);
            ln.scratch.drawn = ln.chunk + 1;
        }
        const double time = r.time;
        if (!source) ln.scratch.hash[i] = sample_hash(settings.seed, ln.cam.pixel(i), ln.cam.index(i));
        ln.scratch.fixed[i] = source ? source->strategy(ln.begin + i) : Strategy{};
        st.throughput = {1, 1, 1};
        st.media = {};
        st.cone_width = 0;
        st.rr_scale = 1, st.eta_scale = 1;
        st.sample = i;
        st.light = false;
        st.crossed = 0;
        st.pdf_dir = 1;
        float fx, fy;
        if (pinhole && !camera_pdf(r.o + r.d, st.pdf_dir, fx, fy)) st.pdf_dir = 0;
        std::vector<PathVertex>& cam = ln.scratch.cam[i];
        std::vector<PathVertex>& lit = ln.scratch.lit[i];
        cam.clear(), lit.clear();
        PathVertex c;
        c.kind = VertexKind::Camera;
        c.p = r.o;
        c.beta = {1, 1, 1};
        cam.push_back(c);
        if (volumetric) {
            ln.scratch.cam_media[i].assign(1, VertexMedia{});
            ln.scratch.lit_media[i].clear();
        }
        // (st and r are not read past here: the pushes below may move the streams.)
        start_light(ln, i, time);
    }

    // The light subpath's first vertex, on a light, and its first ray.
    void start_light(Lane<BdptKernel>& ln, uint32_t i, double time) {
        if (light_cdf.empty() || !(light_cdf.back() > 0) || settings.max_depth < 2) return;
        if (!goes_on(ln, i, true, 1)) return;  // a fixed strategy with s <= 1: no light subpath
        double u = value(ln, i, kStart.pick) * light_cdf.back();
        size_t e = (size_t)(std::upper_bound(light_cdf.begin(), light_cdf.end(), u) - light_cdf.begin());
        e = std::min(e, light_cdf.size() - 1);
        const double pick = start_pick((int32_t)e);
        if (!(pick > 0)) return;
        const float p1 = value(ln, i, kStart.position), p2 = value(ln, i, kStart.position + 1);
        const float d1 = value(ln, i, kStart.direction), d2 = value(ln, i, kStart.direction + 1);
        PathVertex q;
        q.light = (int32_t)e;
        Vec3 beta, dir;
        double pdf_dir;
        if (lights.kind_of(e) == LightSampler::Point) {
            const PointLight& l = points[lights.index_of(e)];
            q.kind = VertexKind::PointLight;
            q.p = l.position;
            q.pdf_fwd = pick;
            double z = 1.0 - 2.0 * d1, s = std::sqrt(std::max(0.0, 1.0 - z * z)), phi = 2.0 * M_PI * d2;
            dir = {s * std::cos(phi), s * std::sin(phi), z};
            pdf_dir = 1.0 / (4.0 * M_PI);
            beta = l.colour * (M_PI / (pick * pdf_dir));  // intensity pi c (light_sampler.h)
        } else {
            AreaLight m;
            const AreaLight& a = area_at((int32_t)e, time, m);
            Vec3 y, n;
            double a_area;
            if (!sample_area_point(a, p1, p2, y, n, a_area) || !(a_area > 0)) return;
            q.kind = VertexKind::AreaLight;
            q.p = y, q.ng = q.ns = n;
            q.pdf_fwd = pick * area_light_position_pdf(a, y);
            dir = cosine_direction(n, d1, d2);
            double cos = dot(dir, n);
            if (!(cos > 0) || !(q.pdf_fwd > 0)) return;
            pdf_dir = cos / M_PI;
            beta = scene.materials[a.material].emission * (cos / (q.pdf_fwd * pdf_dir));
        }
        q.beta = beta;
        ln.scratch.lit[i].push_back(q);
        if (volumetric) ln.scratch.lit_media[i].push_back({light_media[e], light_media[e]});
        if (!(max_component(beta) > 0)) return;
        Ray& r = grow_push(ln.rays);
        r.o = q.kind == VertexKind::AreaLight ? q.p + q.ng * surface_epsilon(q.p, 0.0) : q.p;
        r.d = dir, r.tmax = INFINITY, r.time = (float)time;
        State& st = grow_push(ln.state);
        st.throughput = beta;
        st.media = volumetric ? light_media[e] : MediumStack{};
        st.cone_width = 0;
        st.pdf_dir = pdf_dir;
        st.rr_scale = 1.0 / max_component(beta);
        st.eta_scale = 1;
        st.sample = i;
        st.light = true;
        st.crossed = 0;
    }

    void miss(Lane<BdptKernel>& ln, const Ray& ray, const State& st, const Vec3& tp, int) {
        if (st.light) return;
        if (!runs(ln, st.sample, 0, (int)ln.scratch.cam[st.sample].size() + 1)) return;
        Vec3 le = sky.radiance(ray.d);
        if (!(max_component(le) > 0)) return;
        // Only the camera subpath's two strategies reach the background: weighted as in the path tracer.
        // (The camera ray itself, also past index-matched boundaries: weight 1.)
        const bool seen = ln.scratch.cam[st.sample].size() == 1;
        double wgt = seen || st.pdf_dir == 0 ? 1.0 : power_heuristic(st.pdf_dir, lights.background_pdf(ray.d));
        wgt = settings.strategy_weight(0, (int)ln.scratch.cam[st.sample].size() + 1, wgt);
        ln.cam.L[st.sample] += tp * le * wgt;
    }

    // The surface vertex a ray just reached, pushed onto its subpath; bsdf: the material
    // read with wo = -ray.d (radiance: on a camera subpath).
    void push_surface_vertex(std::vector<PathVertex>& path, const Vertex<State>& v, const Vec3& tp, double eta_i,
                             double eta_t, const Bsdf& bsdf, bool radiance) const {
        PathVertex& pv = path.emplace_back();
        const PathVertex& prev = path[path.size() - 2];
        pv.kind = VertexKind::Surface;
        pv.p = v.s.p, pv.ng = v.s.ng, pv.ns = v.ns, pv.wo = -v.ray.d;
        pv.beta = tp, pv.kd = v.kd;
        pv.eta_i = eta_i, pv.eta_t = eta_t;
        pv.material = v.s.material;
        pv.connectible = bsdf.continuous();
        pv.pdf_fwd = v.st.pdf_dir > 0 ? to_area(v.st.pdf_dir, prev, pv) : 0.0;
        // vertex_bsdf(pv, ...): the same Bsdf unless the normal faces away from wo (then flipped).
        pv.bsdf = dot(pv.wo, pv.ng) < 0 ? vertex_bsdf(pv, v.mat, pv.wo, radiance) : bsdf;
        pv.lambert = pv.bsdf.lambert();
    }

    void hit(Lane<BdptKernel>& ln, const Vertex<State>& v);
    void camera_vertex(Lane<BdptKernel>& ln, const Vertex<State>& v, const MediumStack& after, bool crossing,
                       double eta_i, double eta_t);
    void light_vertex(Lane<BdptKernel>& ln, const Vertex<State>& v, const MediumStack& after, bool crossing,
                      double eta_i, double eta_t);
    void join(Lane<BdptKernel>& ln, uint32_t i, int t, int s, double time);
    void light_sample(Lane<BdptKernel>& ln, uint32_t i, double time, float pick, float u1, float u2);
    double emitter_weight(Lane<BdptKernel>& ln, uint32_t i, double time, const SurfaceHit& s) const;
    void splat_to_camera(Lane<BdptKernel>& ln, uint32_t i, double time);
    void extend(Lane<BdptKernel>& ln, const Vertex<State>& v, const Vec3& tp, std::vector<PathVertex>& path,
                const Bsdf& bsdf, const MediumStack& after, bool crossing, uint32_t bsdf_dim, uint32_t lobe_dim,
                uint32_t rr_dim, bool radiance);

    // Media (bdpt_media.cpp): the free flight of a ray through medium m before its hit h,
    // the medium vertex where it scatters, the index-matched boundaries it passes, the
    // media each vertex's shadow rays start in, and the media around each light.
    bool medium(Lane<BdptKernel>& ln, const Ray& ray, const Hit& h, const State& st, const Medium& m, Vec3& tp, size_t);
    void medium_vertex(Lane<BdptKernel>& ln, const Ray& ray, const State& st, double t, const Vec3& tp, double g);
    void cross_boundary(Lane<BdptKernel>& ln, const Vertex<State>& v);
    void find_light_media();
    void push_media(Lane<BdptKernel>& ln, uint32_t i, bool light, const MediumStack& near,
                    const MediumStack& far) const {
        if (volumetric) (light ? ln.scratch.lit_media : ln.scratch.cam_media)[i].push_back({near, far});
    }
    // The media a shadow ray from vertex k of sample i's camera (or light) subpath toward
    // dir starts in (null outside volumetric scenes).
    const MediumStack* media_toward(Lane<BdptKernel>& ln, uint32_t i, bool light, int k, const Vec3& dir) const {
        if (!volumetric) return nullptr;
        const PathVertex& v = (light ? ln.scratch.lit : ln.scratch.cam)[i][k];
        const VertexMedia& m = (light ? ln.scratch.lit_media : ln.scratch.cam_media)[i][k];
        return v.kind != VertexKind::Medium && dot(dir, v.ng) < 0 ? &m.far : &m.near;
    }
    // What vertex v, reached from direction wo, scatters toward dir: f (times |cos| at a
    // surface) and its solid-angle density.
    Vec3 vertex_f(const PathVertex& v, const Vec3& wo, const Vec3& dir, bool radiance, double& pdf) const {
        if (v.kind == VertexKind::Medium) {
            pdf = hg_phase(-dot(wo, dir), v.g);
            return {pdf, pdf, pdf};
        }
        return v.bsdf.eval(dir, pdf);  // wo is v.wo: the BSDF made with the vertex
    }
    // The solid-angle density with which vertex v, reached from wa, scatters toward wb.
    double vertex_pdf(const PathVertex& v, const Vec3& wa, const Vec3& wb) const {
        if (v.kind == VertexKind::Medium) return hg_phase(-dot(wa, wb), v.g);
        return scatter_pdf(v, scene.materials[v.material], wa, wb);
    }

    // transmittance: only in a scene with volumes (gr.volume), what they let through.
    void unblocked(Lane<BdptKernel>& ln, size_t k, const Vec3* transmittance) {
        const Shadow& q = ln.shadow[k];
        const Vec3 c = transmittance ? q.contribution * transmittance[k] : q.contribution;
        if (q.splat) {
            if (source) source->splat(ln.begin + q.sample, q.x, q.y, c);
            if (splats) (*splats)[ln.chunk].push_back({q.x, q.y, c.x, c.y, c.z});
        } else {
            ln.cam.L[q.sample] += c;
        }
    }
    void finish(Lane<BdptKernel>& ln) {
        for (size_t i = 0; i < ln.n; ++i)
            if (!std::isfinite(ln.cam.L[i].x + ln.cam.L[i].y + ln.cam.L[i].z)) ln.cam.L[i] = {0, 0, 0};
    }
};

}  // namespace bdpt_detail

}  // namespace rt
