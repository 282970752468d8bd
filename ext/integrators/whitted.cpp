// The Whitted integrator as a kernel of the wavefront driver (integrators/driver.h): what a
// hit adds (ambient, emission), the shadow rays it asks for (one a point light, `samples` a
// spherical light, `light_samples` an area light), and the mirror and refracted rays it
// continues by, each carrying its throughput. In a medium (media/medium.h) a ray is
// absorbed by its extinction and gathers the light its medium scatters toward it: the
// single scattering of point and area lights, ray marched (medium() below).
#include "integrators/whitted.h"

#include <vector>

#include "integrators/driver.h"
#include "integrators/specular.h"
#include "lights/sphere_light.h"
#include "sampling/dimensions.h"
#include "shading/glossy.h"
#include "shading/phong.h"

namespace rt {

Vec3 background(const WhittedSettings& s, const Camera& c, const Vec3& d) {
    if (s.environment.present()) return s.environment.lookup(d);
    double t = 0.5 * (dot(d, c.up) + 1.0);
    return s.background_bottom * (1.0 - t) + s.background_top * t;
}

namespace {

// Rays a chunk may carry into one bounce. Glass splits every ray in two; with physical
// materials (reflect + transmit <= 1) the throughput cut-off keeps the count near
// 1 / min_throughput per sample at worst, but a material that amplifies could double it
// every bounce. Past this many, further secondary rays of the chunk are not traced (the
// same ones at any thread count: a chunk is processed in order).
constexpr size_t kMaxChunkRays = 64 * 256;

// Ray marching through a scattering medium: points a ray's stretch (equal steps, one
// offset a ray drawn from its hash), each with a shadow ray to every point light (a
// spherical light's centre) and light_samples to every area light.
constexpr int kMarchSteps = 48;
// Beyond the scene's bounds (planes left out), or where the fog's transmittance falls
// below this, a ray leaving everything gathers no more.
constexpr double kMarchCutoff = 1e-4;
constexpr uint32_t kMediumPoint = 0xffffffffu;  // Shadow::point of an in-scattering shadow ray

// A lit point waiting for its shadow rays: shading is done only for the unblocked ones.
struct ShadePoint {
    Vec3 origin;  // hit point moved off the surface
    Vec3 ns, v;   // shading normal (after bumps), unit vector to the viewer
    Vec3 throughput;
    Vec3 kd;  // diffuse colour after the texture
    int32_t material;
    uint32_t sample;
};

struct Whitted {
    static constexpr size_t kChunk = 256;  // samples a work item: 16 packets of primary rays
    static constexpr bool kCamera = true, kCoherentPrimary = true;
    static constexpr bool kSamplesMedia = true, kDeterministicMedia = true;  // medium() below

    struct State {
        Vec3 throughput;
        uint32_t sample;    // index within the chunk
        double cone_width;  // ray cone width at the ray's origin (scene units), for texture filtering
        MediumStack media;
        uint32_t branch = 0;  // which of the first bounce's glossy rays this one descends from
    };
    // What arrives at the point if nothing blocks the ray: emitted * falloff, shaded by Phong.
    struct Shadow {
        uint32_t point;  // index into the bounce's ShadePoints, or kMediumPoint (emitted: all it adds to `sample`)
        uint32_t sample;
        double weight;   // 1, or 1/samples for one of a spherical or area light's shadow rays
        Vec3 emitted;    // a point light's colour; an area light's L_e times the solid angle the sample stands for
        double falloff;  // a point light's 1 / (c0 + c1 d + c2 d^2); 1 for an area light
    };
    struct Scratch {
        Stream<ShadePoint> points;
        AreaLight moving_now;  // a moving area light where it is at the current ray's time
        // This bounce's dimensions: every sample at one bounce has drawn the same ones, so
        // one cursor a chunk stands for each sample's. The light region holds a pair for
        // each shadow ray a point may ask for, bounce after bounce; the glossy region, past
        // it, a block a first-bounce branch (its reflected, then its refracted pair).
        Dims light_dims{0}, glossy_dims{0};
        Dims bounce_lights{0}, bounce_glossy{0};
    };

    const Scene& scene;
    const Camera& camera;
    const WhittedSettings& settings;
    const std::vector<AreaLight>& area;
    double spread;
    bool transparent_shadows = false;
    size_t light_rays = 0;    // shadow rays a lit point may need (a spherical light takes `samples`)
    uint32_t glossy = 1;      // glossy rays a first-bounce hit may spawn
    size_t scatter_rays = 0;  // shadow rays a marching point asks for (0: no medium scatters)
    Bounds3 reach;            // the scene's finite bounds and its lights: where fog is marched

    Whitted(const Scene& sc, const Camera& cam, const WhittedSettings& st)
        : scene(sc),
          camera(cam),
          settings(st),
          area(lights_or_none(st.area_lights)),
          spread(cone_spread(cam, st.texture_filtering)) {
        for (const Material& m : scene.materials) transparent_shadows |= m.transparent();
        for (const PointLight& l : scene.lights) light_rays += light_pairs(l);
        // Area lights (emissive primitives) follow the point lights in the same numbering.
        for (const AreaLight& a : area) light_rays += (size_t)scene.materials[a.material].light_samples;
        for (const Material& m : scene.materials)
            if (m.roughness > 0) glossy = std::max(glossy, (uint32_t)m.glossy_samples);
        bool scatters = false;
        for (const Medium& m : scene.media) scatters |= max_component(m.sigma_s) > 0;
        if (!scatters) return;
        scatter_rays = scene.lights.size();
        for (const AreaLight& a : area) scatter_rays += (size_t)scene.materials[a.material].light_samples;
        for (const AnalyticPrim& p : scene.analytic().prims)
            if (p.kind != ShapeKind::Plane) {
                const Bounds3 b = prim_world_bounds(scene.analytic(), p);
                reach.extend(b.lo), reach.extend(b.hi);
            }
        for (const MeshInstance& inst : scene.instances()) {
            const Bounds3& m = inst.shape->mesh().bounds;
            const Bounds3 b = transform_bounds(inst.world_from_object, m.lo, m.hi);
            reach.extend(b.lo), reach.extend(b.hi);
        }
        for (const PointLight& l : scene.lights) reach.extend(l.position);
    }
    static uint32_t light_pairs(const PointLight& l) { return l.radius > 0 ? (uint32_t)l.samples : 1; }

    // Field by field (a State built aside and copied in stalled on its store forwards);
    // the media stack is empty, its entries past `count` never read.
    void primary(Lane<Whitted>&, State& ps, const Ray&, uint32_t i) {
        ps.throughput = {1, 1, 1}, ps.sample = i, ps.cone_width = 0.0, ps.media.count = 0, ps.branch = 0;
    }
    size_t next_capacity(size_t m, int depth) const { return 2 * m * (depth == 0 ? glossy : 1); }
    size_t shadow_capacity(size_t m) const { return m * (light_rays + kMarchSteps * scatter_rays); }
    void bounce(Lane<Whitted>& ln, size_t m, int depth) {
        ln.scratch.points.reset(m);
        if (depth == 0) {  // a chunk's first bounce: the regions start afresh
            const uint32_t bounces = (uint32_t)settings.max_depth + 1;
            Dims d(kCameraDims);
            ln.scratch.light_dims = d.take(2 * (uint32_t)light_rays * bounces);
            ln.scratch.glossy_dims = d.take(4 * glossy * bounces);
        }
        ln.scratch.bounce_lights = ln.scratch.light_dims.take(2 * (uint32_t)light_rays);
        ln.scratch.bounce_glossy = ln.scratch.glossy_dims.take(4 * glossy);
    }

    void miss(Lane<Whitted>& ln, const Ray& ray, const State& st, const Vec3& tp, int) {
        ln.cam.L[st.sample] += tp * background(settings, camera, ray.d);
        if (RT_RECORDING(ln.rec)) ln.rec->term(TermKind::Background, tp * background(settings, camera, ray.d));
    }

    void hit(Lane<Whitted>& ln, const Vertex<State>& v) {
        // Read once: the stores below through L and the streams could alias ln.rec.
        Recorder* const rec = ln.rec;
        const Ray& ray = v.ray;
        const State& st = v.st;
        const SurfaceHit& s = v.s;
        const Material& mat = v.mat;
        const Vec3& tp = v.tp;
        const int depth = v.depth;
        Vec3& L = ln.cam.L[st.sample];
        L += tp * v.kd * settings.ambient;
        if (RT_RECORDING(rec)) rec->term(TermKind::Ambient, tp * v.kd * settings.ambient);
        // An emitter is seen (by the camera, in mirrors, through glass) from its front.
        if (s.front && mat.emissive()) {
            L += tp * mat.emission;
            if (RT_RECORDING(rec)) rec->term(TermKind::Emission, tp * mat.emission);
        }
        double eps = surface_epsilon(s.p, v.hit.t);
        Vec3 origin = s.p + s.ng * eps;
        Stream<ShadePoint>& points = ln.scratch.points;
        uint32_t point = (uint32_t)points.size;
        const uint32_t pixel = ln.cam.pixel(st.sample), index = ln.cam.index(st.sample);
        points.push() = {origin, v.ns, -ray.d, tp, v.kd, s.material, st.sample};
        Dims dims = ln.scratch.bounce_lights;
        // Lights behind the surface get no shadow ray.
        int32_t light_index = 0;
        for (const PointLight& light : scene.lights) {
            const int32_t j = light_index++;
            Dims own = dims.take(2 * light_pairs(light));
            Vec3 to = light.position - origin;
            double dist = length(to);
            if (!(dist > 0)) continue;
            if (light.radius > 0 && dist > light.radius) {
                // A spherical light: `samples` shadow rays into the cone it fills, each
                // direction from the sampler's dimensions for this (pixel, sample).
                for (int k = 0; k < light.samples; ++k) {
                    float u1, u2;
                    sample_pair(settings.sampler, settings.seed, pixel, index, own.next_2d(), u1, u2);
                    ConeSample c = sample_sphere_cone(to, dist, light.radius, u1, u2);
                    if (dot(v.ns, c.dir) <= 0) {
                        if (RT_RECORDING(rec)) rec->behind(LightKind::Point, j, c.dir);
                        continue;
                    }
                    ln.shadow_ray(origin, c.dir, c.dist * (1.0 - 1e-7), ray.time,
                                  {point, st.sample, 1.0 / light.samples, light.colour, light.attenuation(dist)},
                                  st.media);
                    if (RT_RECORDING(rec)) rec->shadow(LightKind::Point, j);
                }
                continue;
            }
            Vec3 l = to / dist;
            if (dot(v.ns, l) <= 0) {
                if (RT_RECORDING(rec)) rec->behind(LightKind::Point, j, l);
                continue;
            }
            // Stop just short of the light, which is not geometry but must not be passed.
            ln.shadow_ray(origin, l, dist * (1.0 - 1e-7), ray.time,
                          {point, st.sample, 1.0, light.colour, light.attenuation(dist)}, st.media);
            if (RT_RECORDING(rec)) rec->shadow(LightKind::Point, j);
        }
        // Area lights: light_samples points on each emitter (lights/area_light.h).
        for (const AreaLight& a : area) {
            const int32_t j = (int32_t)(&a - area.data());
            const AreaLight& al = a.motion ? (ln.scratch.moving_now = moved(a, ray.time)) : a;
            const Material& em = scene.materials[al.material];
            Dims own = dims.take(2 * (uint32_t)em.light_samples);
            for (int k = 0; k < em.light_samples; ++k) {
                float u1, u2;
                sample_pair(settings.sampler, settings.seed, pixel, index, own.next_2d(), u1, u2);
                EmitterSample e;
                if (!sample_area_light(al, origin, u1, u2, e)) continue;
                if (dot(v.ns, e.dir) <= 0) {
                    if (RT_RECORDING(rec)) rec->behind(LightKind::Area, j, e.dir);
                    continue;
                }
                // Stop short of the emitter's own surface at the sample point.
                double tmax = e.dist - 2.0 * surface_epsilon(origin + e.dir * e.dist, e.dist);
                if (!(tmax > 0)) continue;
                ln.shadow_ray(origin, e.dir, tmax, ray.time,
                              {point, st.sample, 1.0 / em.light_samples, em.emission * e.weight, 1.0}, st.media);
                if (RT_RECORDING(rec)) rec->shadow(LightKind::Area, j);
            }
        }
        // A hit on glass spawns up to two rays (reflected and refracted), each `glossy`
        // of them at a rough first bounce.
        const uint32_t spread_rays = depth == 0 ? glossy : 1;
        if (depth >= settings.max_depth || ln.next_rays.size + 2 * spread_rays > kMaxChunkRays) return;
        // Glossy: `rays` perturbed copies of each ray below, each with 1/rays of its weight.
        const bool rough = mat.roughness > 0;
        const uint32_t rays = rough ? spread_rays : 1;
        const double alpha = glossy_alpha(mat.roughness);
        // Branch k's reflected (which 0) or refracted (1) lobe values.
        auto lobe = [&](uint32_t k, int which, double& u1, double& u2) {
            Dims branch = ln.scratch.bounce_glossy;
            branch.skip(4 * (depth == 0 ? k : st.branch));
            const uint32_t reflected = branch.next_2d(), refracted = branch.next_2d();
            float f1, f2;
            sample_pair(settings.sampler, settings.seed, pixel, index, which ? refracted : reflected, f1, f2);
            u1 = f1, u2 = f2;
        };
        // Mirror weight, plus the Fresnel-reflected share of a transparent surface.
        const Vec3& ns = v.ns;
        const SpecularSplit sp = specular_split(scene, st.media, s, mat, ray.d, ns);
        if (sp.refracts) {
            Vec3 tt = tp * mat.transmit * (1.0 - sp.F);
            if (max_component(tt) >= settings.min_throughput) {
                Vec3 tk = tt / (double)rays;
                for (uint32_t k = 0; k < rays; ++k) {
                    Vec3 dir = sp.t_dir;
                    if (rough) {
                        double u1, u2;
                        lobe(k, 1, u1, u2);
                        dir = glossy_refract(ray.d, ns, s.ng, sp.eta_i / sp.eta_t, alpha, u1, u2, sp.t_dir);
                    }
                    set_ray(ln.next_rays.push(), s.p - s.ng * eps, dir, INFINITY, ray.time);
                    ln.next_state.push() = {tk, st.sample, v.cone, sp.after, depth == 0 && rough ? k : st.branch};
                    if (RT_RECORDING(rec)) rec->spawn(RayKind::Refracted).branch = (int32_t)k;
                }
            }
        }
        if (max_component(sp.mirror) > 0) {
            Vec3 tr = tp * sp.mirror;
            if (max_component(tr) >= settings.min_throughput) {
                const Vec3 r = mirror_direction(ray.d, ns, s.ng);
                Vec3 trk = rough ? tr / (double)rays : tr;
                for (uint32_t k = 0; k < rays; ++k) {
                    Vec3 dir = r;
                    if (rough) {
                        double u1, u2;
                        lobe(k, 0, u1, u2);
                        dir = glossy_reflect(ray.d, ns, s.ng, alpha, u1, u2);
                    }
                    set_ray(ln.next_rays.push(), origin, dir, INFINITY, ray.time);
                    ln.next_state.push() = {trk, st.sample, v.cone, st.media, depth == 0 && rough ? k : st.branch};
                    if (RT_RECORDING(rec)) rec->spawn(RayKind::Reflected).branch = (int32_t)k;
                }
            }
        }
    }

    void unblocked(Lane<Whitted>& ln, size_t k, const Vec3* transmittance) {
        const Shadow& q = ln.shadow[k];
        const Vec3 t = transmittance ? transmittance[k] : Vec3(1, 1, 1);
        if (q.point == kMediumPoint) {
            const Vec3 c = q.emitted * t * q.falloff;
            ln.cam.L[q.sample] += c;
            if (RT_RECORDING(ln.rec)) ln.rec->term(TermKind::Scattered, c);
            return;
        }
        const ShadePoint& pt = ln.scratch.points[q.point];
        const Material& mat = scene.materials[pt.material];
        const int bands = settings.toon_bands;
        const Vec3& l = ln.shadow_rays[k].d;
        Vec3 c = (bands ? toon(pt.kd, mat, pt.ns, l, pt.v, bands) : phong(pt.kd, mat, pt.ns, l, pt.v)) * q.emitted *
                 q.falloff;
        ln.cam.L[pt.sample] += c * pt.throughput * (t * q.weight);
        if (RT_RECORDING(ln.rec)) {
            // Phong's two lobes apart: the diffuse one, and the specular one as the rest.
            const Vec3 all = c * pt.throughput * (t * q.weight);
            const double cosine = std::max(0.0, dot(pt.ns, l));
            const Vec3 diffuse = pt.kd * (bands ? toon_level(cosine, bands) : cosine) * q.emitted * q.falloff *
                                 pt.throughput * (t * q.weight);
            ln.rec->term(TermKind::Diffuse, diffuse);
            ln.rec->term(TermKind::Specular, all - diffuse);
        }
    }
    void finish(Lane<Whitted>&) {}

    // The ray `ray` travels through medium m to its hit h (or out of everything): tp takes
    // the transmittance; where m scatters, points along the way ask for shadow rays, whose
    // light the medium scatters toward the ray (Henyey-Greenstein) times the transmittance
    // from the ray's start: sum over points of tp Tr(0, t) sigma_s(t) dt phase L_light Tr_shadow.
    bool medium(Lane<Whitted>& ln, const Ray& ray, const Hit& h, const State& st, const Medium& m, Vec3& tp, size_t) {
        const int32_t solid = st.media.top_solid();
        PlacedGrid g;
        const bool grid = scene.placed_grid(m, solid, g);
        const Vec3 st_coef = m.sigma_t();
        if (scatter_rays && max_component(m.sigma_s) > 0) {
            double end = h.hit() ? (double)h.t : far_end(ray, st_coef);
            if (end > 0) march(ln, ray, st, m, grid ? &g : nullptr, tp, end);
        }
        tp *= grid ? transmittance(st_coef, march_optical(g, ray.o, ray.d, 0.0, h.hit() ? (double)h.t : INFINITY))
                   : transmittance(st_coef, h.hit() ? h.t : INFINITY);
        return false;
    }
    // Where a ray leaving everything stops gathering: the far side of `reach`, or sooner
    // where the fog has dimmed it below kMarchCutoff.
    double far_end(const Ray& r, const Vec3& sigma_t) const {
        double lo = 0, hi = INFINITY;
        const double o[3] = {r.o.x, r.o.y, r.o.z}, d[3] = {r.d.x, r.d.y, r.d.z};
        const double a[3] = {reach.lo.x, reach.lo.y, reach.lo.z}, b[3] = {reach.hi.x, reach.hi.y, reach.hi.z};
        for (int k = 0; k < 3; ++k) {
            if (d[k] == 0) {
                if (o[k] < a[k] || o[k] > b[k]) return 0;
                continue;
            }
            double t0 = (a[k] - o[k]) / d[k], t1 = (b[k] - o[k]) / d[k];
            if (t0 > t1) std::swap(t0, t1);
            lo = std::max(lo, t0), hi = std::min(hi, t1);
        }
        if (!(hi > lo)) return 0;
        double s = INFINITY;  // the least extinction that is not zero
        for (double c : {sigma_t.x, sigma_t.y, sigma_t.z})
            if (c > 0) s = std::min(s, c);
        return std::min(hi, -std::log(kMarchCutoff) / s);
    }
    void march(Lane<Whitted>& ln, const Ray& ray, const State& st, const Medium& m, const PlacedGrid* g, const Vec3& tp,
               double end) {
        TrackRng rng(ray_seed(ray.o, ray.d, settings.seed));
        const double dt = end / kMarchSteps, offset = rng.next();
        const Vec3 st_coef = m.sigma_t();
        double tau = 0, at = 0;  // a grid's optical depth per unit of sigma, up to `at`
        for (int k = 0; k < kMarchSteps; ++k) {
            const double t = (k + offset) * dt;
            const Vec3 x = ray.o + ray.d * t;
            double dens = 1;
            if (g) {
                tau += march_optical(*g, ray.o, ray.d, at, t);
                at = t;
                dens = g->density(x);
                if (!(dens > 0)) continue;
            }
            const Vec3 c = tp * transmittance(st_coef, g ? tau : t) * m.sigma_s * (dens * dt);
            if (!(max_component(c) > 0)) continue;
            for (size_t j = 0; j < scene.lights.size(); ++j) {
                const PointLight& light = scene.lights[j];
                const Vec3 to = light.position - x;
                const double dist = length(to);
                if (!(dist > 0)) continue;
                const Vec3 l = to / dist;
                // A point light's intensity is pi x its colour (over the falloff), as the
                // path tracer takes it (lights/light_sampler.h): the single scattering here
                // is the path tracer's, and a white Lambertian wall shows the colour.
                ln.shadow_ray(x, l, dist * (1.0 - 1e-7), ray.time,
                              {kMediumPoint, st.sample, 1.0, c * light.colour * (M_PI * hg_phase(dot(ray.d, l), m.g)),
                               light.attenuation(dist)},
                              st.media);
                if (RT_RECORDING(ln.rec)) ln.rec->shadow(LightKind::Point, (int32_t)j).medium_t = t;
            }
            for (size_t ai = 0; ai < area.size(); ++ai) {
                const AreaLight& a = area[ai];
                const AreaLight& al = a.motion ? (ln.scratch.moving_now = moved(a, ray.time)) : a;
                const Material& em = scene.materials[al.material];
                for (int j = 0; j < em.light_samples; ++j) {
                    const double u1 = rng.next(), u2 = rng.next();
                    EmitterSample e;
                    if (!sample_area_light(al, x, u1, u2, e)) continue;
                    const double tmax = e.dist - 2.0 * surface_epsilon(x + e.dir * e.dist, e.dist);
                    if (!(tmax > 0)) continue;
                    const Vec3 li = em.emission * e.weight * (hg_phase(dot(ray.d, e.dir), m.g) / em.light_samples);
                    ln.shadow_ray(x, e.dir, tmax, ray.time, {kMediumPoint, st.sample, 1.0, c * li, 1.0}, st.media);
                    if (RT_RECORDING(ln.rec)) ln.rec->shadow(LightKind::Area, (int32_t)ai).medium_t = t;
                }
            }
        }
    }
};

}  // namespace

RayCounts render_whitted(const Scene& scene, const Camera& camera, const SampleBatch& samples,
                         const WhittedSettings& settings, const SampleOutputs& out) {
    Whitted kernel(scene, camera, settings);
    return render_samples(scene, camera, samples, kernel, settings.threads, out);
}

}  // namespace rt
