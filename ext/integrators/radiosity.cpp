// The radiosity integrator's camera pass as a kernel of the wavefront driver
// (integrators/driver.h): a hit adds its emission and its share of the solution, and
// continues by its mirror and refracted rays. Only a diffuse surface the mesh does not
// carry asks for more: a light sample's shadow ray and a gather ray (radiosity.h).
#include "integrators/radiosity.h"

#include "integrators/driver.h"
#include "integrators/specular.h"
#include "lights/light_sampler.h"
#include "sampling/dimensions.h"
#include "shading/bsdf.h"

namespace rt {

namespace {

constexpr size_t kMaxChunkRays = 64 * 256;  // as Whitted's: a chunk's rays in one bounce

// The dimensions a gather at an unmeshed surface reads, a set for each bounce (a mirror's
// ray may reach one too), after the camera's: its light sample, its gather ray, and the
// light sample where that ray meets another unmeshed surface.
struct GatherDims {
    uint32_t light, pick, gathered_pick, direction, gathered_light, count;
};
constexpr GatherDims gather_layout() {
    Dims d(0);
    GatherDims g{};
    g.light = d.next_2d();
    g.pick = d.next_1d();
    g.gathered_pick = d.next_1d();
    g.direction = d.next_2d();
    g.gathered_light = d.next_2d();
    g.count = d.first();
    return g;
}
constexpr GatherDims kGather = gather_layout();

struct Radiosity {
    static constexpr size_t kChunk = 256;
    static constexpr bool kCamera = true, kCoherentPrimary = true;
    struct State {
        Vec3 throughput;
        uint32_t sample;
        double cone_width;
        MediumStack media;
        bool gather = false;  // a gather ray: its hit gives the solution's radiosity (or its direct light)
        uint32_t sub = 0;     // which of its camera sample's gathers (settings.gathers)
    };
    struct Shadow {
        uint32_t sample;
        Vec3 contribution;  // added if the shadow ray reaches the light
    };
    struct Scratch {
        uint32_t leaf = UINT32_MAX;  // the leaf the lane's last lookup found (RadiosityMesh::leaf's hint)
    };

    const Scene& scene;
    const Camera& camera;
    const RadiositySettings& settings;
    const RadiosityMesh* mesh;
    double spread;
    bool transparent_shadows = false;
    // The solution holds no light from the background: neither does a gather.
    Background dark;
    const std::vector<PointLight> no_points;
    // A gather ray's hit's direct light: point lights and emitters; and where the camera
    // gathers, the emitters only (no_points: it traces the point lights).
    LightSampler lights, emitters;

    Radiosity(const Scene& sc, const Camera& cam, const RadiositySettings& st)
        : scene(sc),
          camera(cam),
          settings(st),
          mesh(st.solution ? &st.solution->mesh : nullptr),
          spread(cone_spread(cam, st.texture_filtering)),
          lights(sc.lights, lights_or_none(st.area_lights), sc.materials, dark),
          emitters(no_points, lights_or_none(st.area_lights), sc.materials, dark) {}

    void primary(Lane<Radiosity>&, State& ps, const Ray&, uint32_t i) {
        ps.throughput = {1, 1, 1}, ps.sample = i, ps.cone_width = 0.0, ps.media.count = 0, ps.gather = false,
        ps.sub = 0;
    }
    size_t next_capacity(size_t m, int) const { return (2 + gathers()) * m; }
    size_t shadow_capacity(size_t m) const { return m * (gathers() + scene.lights.size() + 1); }
    size_t gathers() const { return (size_t)settings.gathers; }  // at least 1 (integrator_settings)
    void bounce(Lane<Radiosity>&, size_t, int) {}

    Vec3 background(const Vec3& d) const {
        if (settings.environment.present()) return settings.environment.lookup(d);
        double t = 0.5 * (dot(d, camera.up) + 1.0);
        return settings.background_bottom * (1.0 - t) + settings.background_top * t;
    }
    void miss(Lane<Radiosity>& ln, const Ray& ray, const State& st, const Vec3& tp, int) {
        if (!st.gather) ln.cam.L[st.sample] += tp * background(ray.d);
    }

    // Sample i's values of the gather dimensions of the vertex at `depth`, for its gather
    // j: u(kGather.x). A camera sample's gathers are the pixel's samples index x gathers + j
    // of those dimensions, so that they are stratified among themselves as well.
    auto values(Lane<Radiosity>& ln, uint32_t i, int depth, uint32_t j) const {
        const uint32_t pixel = ln.cam.pixel(i), index = ln.cam.index(i) * (uint32_t)gathers() + j;
        const uint32_t b = kCameraDims + kGather.count * (uint32_t)depth;
        return [this, pixel, index, b](uint32_t dim) {
            return sample_value(settings.sampler, settings.seed, pixel, index, b + dim);
        };
    }
    // Final gathering at a diffuse surface the mesh does not carry (radiosity.h): the point
    // lights traced (a shadow ray each, as at a meshed surface), and for each of
    // settings.gathers, the direct light of one emitter sample (a shadow ray) and a
    // cosine-distributed gather ray, each weighing 1 / gathers. The surface is read as the
    // solution reads every surface: its Lambertian lobe alone.
    void gather(Lane<Radiosity>& ln, const Vertex<State>& v) {
        const Bsdf bsdf = lambert(v);
        const double share = 1.0 / (double)gathers();
        point_lights(ln, v);
        for (uint32_t j = 0; j < (uint32_t)gathers(); ++j) {
            const auto u = values(ln, v.st.sample, v.depth, j);
            direct(ln, emitters, v, bsdf, u(kGather.pick), u(kGather.light), u(kGather.light + 1), share);
            BsdfSample bs;
            if (!bsdf.sample(0.0, u(kGather.direction), u(kGather.direction + 1), bs)) continue;
            const Vec3 tp = v.tp * bs.weight * share;
            if (max_component(tp) < settings.min_throughput * share) continue;
            set_ray(ln.next_rays.push(), v.s.p + v.s.ng * surface_epsilon(v.s.p, v.hit.t), bs.wi, INFINITY, v.ray.time);
            ln.next_state.push() = {tp, v.st.sample, v.cone, v.st.media, true, j};
        }
    }
    // Where a gather ray meets another unmeshed surface: that surface's direct light, from
    // the dimensions of the gather that sent it (one bounce before).
    void gathered(Lane<Radiosity>& ln, const Vertex<State>& v) {
        const auto u = values(ln, v.st.sample, v.depth - 1, v.st.sub);
        direct(ln, lights, v, lambert(v), u(kGather.gathered_pick), u(kGather.gathered_light),
               u(kGather.gathered_light + 1), 1.0);
    }
    static Bsdf lambert(const Vertex<State>& v) {
        Material m;
        m.kd = v.kd;
        return Bsdf(m, v.kd, v.ns, v.s.ng, -v.ray.d);
    }
    // One light sample at v, as the path tracer's, its shadow ray queued.
    void direct(Lane<Radiosity>& ln, const LightSampler& from, const Vertex<State>& v, const Bsdf& bsdf, float pick,
                float u1, float u2, double share) {
        const SurfaceHit& s = v.s;
        LightSample ls;
        if (!from.sample(s.p, v.ray.time, pick, u1, u2, ls)) return;
        double pdf;
        const Vec3 c = v.tp * bsdf.eval(ls.dir, pdf) * ls.li * share;
        if (max_component(c) > 0) shadow_toward(ln, v, ls.dir, ls.dist, c);
    }
    // A shadow ray from v toward unit `to`, a light `dist` away, leaving off the surface on
    // that side (aim_shadow_ray); c is added if it gets through.
    void shadow_toward(Lane<Radiosity>& ln, const Vertex<State>& v, const Vec3& to, double dist, const Vec3& c) {
        const SurfaceHit& s = v.s;
        const double eps = surface_epsilon(s.p, v.hit.t);
        const Vec3 o = s.p + s.ng * (dot(to, s.ng) > 0 ? eps : -eps);
        Vec3 dir;
        double tmax;
        aim_shadow_ray(s.p, o, to, dist, dir, tmax);
        if (tmax > 0) ln.shadow_ray(o, dir, tmax, v.ray.time, {v.st.sample, c});
    }
    // The point lights' direct light at v, as the solution counts it (kd x colour x falloff
    // x cos: a point light's irradiance pi colour falloff cos, times kd / pi), each by a
    // shadow ray; spherical lights as points, as the solution shoots them.
    void point_lights(Lane<Radiosity>& ln, const Vertex<State>& v) {
        for (const PointLight& l : scene.lights) {
            const Vec3 d = l.position - v.s.p;
            const double r = length(d);
            if (!(r > 0)) continue;
            const Vec3 to = d / r;
            const double c = dot(v.ns, to);
            if (c > 0) shadow_toward(ln, v, to, r, v.tp * v.kd * l.colour * (l.attenuation(r) * c));
        }
    }
    void unblocked(Lane<Radiosity>& ln, size_t k, const Vec3*) {
        ln.cam.L[ln.shadow[k].sample] += ln.shadow[k].contribution;
    }

    void hit(Lane<Radiosity>& ln, const Vertex<State>& v) {
        const Ray& ray = v.ray;
        const State& st = v.st;
        const SurfaceHit& s = v.s;
        const Material& mat = v.mat;
        const Vec3& tp = v.tp;
        Vec3& L = ln.cam.L[st.sample];
        // A gather ray adds no emission: the light sample beside it stands for the lights.
        if (s.front && mat.emissive() && !st.gather) L += tp * mat.emission;
        uint32_t f;
        double fs, ft;
        // A cluster's one value is the light a fine mesh passes on, too coarse to be seen:
        // the camera sees it by final gathering, as a surface the mesh does not carry, and
        // only a gather ray looks it up (a Bezier hit's lookup intersects its patch again).
        // Only a diffuse surface is looked up: a mirror's or glass's hit needs no lookup.
        // A moving solid is meshed where it is at shutter open: it passes on the light it
        // gets there. The camera sees it by gathering too (its light changes as it moves),
        // and a gather ray finds it in the mesh where the hit is at shutter open.
        const bool diffuse = max_component(v.kd) > 0;
        const bool moving = scene.moves(s.solid);
        const bool looked = diffuse && mesh && (st.gather || !(mesh->clustered(s.solid) || moving));
        Vec3 p = s.p, ng = s.ng;
        if (looked && moving) scene.at_shutter_open(s.solid, ray.time, p, ng);
        const bool seen = looked && mesh->locate(s.solid, p, ng, s.front, v.hit.prim_id, v.hit.u, v.hit.v, f, fs, ft);
        // The camera's own view of a meshed surface traces the point lights' light again
        // (sharp shadows, where the elements would show theirs as steps) and takes the
        // rest from the solution; a gather ray takes all of it from the solution, but at a
        // cluster only the indirect light: its one value would spread the direct light
        // over its whole area (a small solid's lit top and dark foot alike), and at a moving
        // solid (its direct light was found where it is at open), so the direct light there
        // is sampled as at a surface the mesh does not carry.
        const bool indirect_only = seen && (mesh->faces[f].kind == RadFaceKind::Cluster || moving);
        if (seen) {
            const RadPart part = st.gather ? (indirect_only ? RadPart::Indirect : RadPart::All)
                                           : (scene.lights.empty() ? RadPart::All : RadPart::WithoutPoints);
            L += tp * v.kd * mesh->irradiance(f, fs, ft, &ln.scratch.leaf, part) * (1.0 / M_PI);
            if (!st.gather) point_lights(ln, v);
        }
        if (st.gather) {
            if (diffuse && (!seen || indirect_only)) gathered(ln, v);
            return;
        }
        if (v.depth >= settings.max_depth || ln.next_rays.size + 2 + gathers() > kMaxChunkRays) return;
        if (diffuse && !seen && mesh) gather(ln, v);
        const double eps = surface_epsilon(s.p, v.hit.t);
        const Vec3 origin = s.p + s.ng * eps;
        const Vec3& ns = v.ns;
        const SpecularSplit sp = specular_split(scene, st.media, s, mat, ray.d, ns);
        if (sp.refracts) {
            Vec3 tt = tp * mat.transmit * (1.0 - sp.F);
            if (max_component(tt) >= settings.min_throughput) {
                set_ray(ln.next_rays.push(), s.p - s.ng * eps, sp.t_dir, INFINITY, ray.time);
                ln.next_state.push() = {tt, st.sample, v.cone, sp.after};
            }
        }
        if (max_component(sp.mirror) > 0) {
            Vec3 tr = tp * sp.mirror;
            if (max_component(tr) >= settings.min_throughput) {
                const Vec3 r = mirror_direction(ray.d, ns, s.ng);
                set_ray(ln.next_rays.push(), origin, r, INFINITY, ray.time);
                ln.next_state.push() = {tr, st.sample, v.cone, st.media};
            }
        }
    }
    void finish(Lane<Radiosity>&) {}
};

}  // namespace

RayCounts render_radiosity(const Scene& scene, const Camera& camera, const SampleBatch& samples,
                           const RadiositySettings& settings, const SampleOutputs& out) {
    Radiosity kernel(scene, camera, settings);
    return render_samples(scene, camera, samples, kernel, settings.threads, out);
}

}  // namespace rt
