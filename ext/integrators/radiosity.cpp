// The radiosity integrator's camera pass as a kernel of the wavefront driver
// (integrators/driver.h): no shadow rays; a hit adds its emission and its share of the
// solution, and continues by its mirror and refracted rays.
#include "integrators/radiosity.h"

#include "integrators/driver.h"
#include "integrators/specular.h"

namespace rt {

namespace {

constexpr size_t kMaxChunkRays = 64 * 256;  // as Whitted's: a chunk's rays in one bounce

struct Radiosity {
    static constexpr size_t kChunk = 256;
    static constexpr bool kCamera = true, kCoherentPrimary = true;
    struct State {
        Vec3 throughput;
        uint32_t sample;
        double cone_width;
        MediumStack media;
    };
    struct Shadow {};
    struct Scratch {};

    const Scene& scene;
    const Camera& camera;
    const RadiositySettings& settings;
    const RadiosityMesh* mesh;
    double spread;
    bool transparent_shadows = false;

    Radiosity(const Scene& sc, const Camera& cam, const RadiositySettings& st)
        : scene(sc),
          camera(cam),
          settings(st),
          mesh(st.solution ? &st.solution->mesh : nullptr),
          spread(cone_spread(cam, st.texture_filtering)) {}

    void primary(Lane<Radiosity>&, State& ps, const Ray&, uint32_t i) {
        ps.throughput = {1, 1, 1}, ps.sample = i, ps.cone_width = 0.0, ps.media.count = 0;
    }
    size_t next_capacity(size_t m, int) const { return 2 * m; }
    size_t shadow_capacity(size_t) const { return 0; }
    void bounce(Lane<Radiosity>&, size_t, int) {}

    Vec3 background(const Vec3& d) const {
        if (settings.environment.present()) return settings.environment.lookup(d);
        double t = 0.5 * (dot(d, camera.up) + 1.0);
        return settings.background_bottom * (1.0 - t) + settings.background_top * t;
    }
    void miss(Lane<Radiosity>& ln, const Ray& ray, const State& st, const Vec3& tp, int) {
        ln.cam.L[st.sample] += tp * background(ray.d);
    }

    void hit(Lane<Radiosity>& ln, const Vertex<State>& v) {
        const Ray& ray = v.ray;
        const State& st = v.st;
        const SurfaceHit& s = v.s;
        const Material& mat = v.mat;
        const Vec3& tp = v.tp;
        Vec3& L = ln.cam.L[st.sample];
        if (s.front && mat.emissive()) L += tp * mat.emission;
        uint32_t f;
        double fs, ft;
        if (mesh && max_component(v.kd) > 0 &&
            mesh->locate(s.solid, s.p, s.front, v.hit.prim_id, v.hit.u, v.hit.v, f, fs, ft))
            L += tp * v.kd * mesh->irradiance(f, fs, ft) * (1.0 / M_PI);
        if (v.depth >= settings.max_depth || ln.next_rays.size + 2 > kMaxChunkRays) return;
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
    void unblocked(Lane<Radiosity>&, size_t, const Vec3*) {}
    void finish(Lane<Radiosity>&) {}
};

}  // namespace

RayCounts render_radiosity(const Scene& scene, const Camera& camera, const SampleBatch& samples,
                           const RadiositySettings& settings, const SampleOutputs& out) {
    Radiosity kernel(scene, camera, settings);
    return render_samples(scene, camera, samples, kernel, settings.threads, out);
}

}  // namespace rt
