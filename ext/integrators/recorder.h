// The ray tree of a few samples, recorded by the integrators themselves as they trace
// them (`rt explain`, raytracer/explain.py): every ray with its hit, every shadow ray with
// what blocked it, and every term the integrator added to a sample. A render passes a null
// recorder (SampleOutputs::recorder) and each hook is one untaken branch; a recording batch
// is one pixel on one thread (bindings/recorder.cpp), so the hooks see its rays in order.
//
// The hooks mirror the driver's loop (integrators/driver.h): the driver registers the
// camera rays, says which ray (at) or shadow ray (at_shadow) the kernel is about to handle,
// and reports each bounce's shadow results; the kernel reports the terms it adds (term),
// the shadow rays it queues (shadow) and the rays it continues by (spawn), right where it
// adds or queues them, so the record is of the real computation. The terms of a sample sum
// to its radiance (what the film receives), which the recorder also keeps.
#pragma once
#include <cstdint>
#include <vector>

#include "math.h"
#include "tracing.h"

// A hook's test: recording is the rare case (rt explain), a render never takes it.
#define RT_RECORDING(rec) __builtin_expect((rec) != nullptr, 0)

namespace rt {

class Scene;
struct SurfaceHit;

enum class RayKind : int32_t { Camera = 0, Reflected = 1, Refracted = 2, Bounce = 3 };
// Ambient, emission seen, diffuse and specular of a light, the background, a path's light
// sample (next-event estimation), a photon map's caustic estimate, a volume's light.
enum class TermKind : int32_t {
    Ambient = 0,
    Emission = 1,
    Diffuse = 2,
    Specular = 3,
    Background = 4,
    LightSample = 5,
    Caustic = 6,
    Volume = 7,    // the light a volume sends back along a ray (gr.volume)
    Scattered = 8  // a light's light a medium scatters toward a ray (Whitted's single scattering)
};
// The light a shadow ray goes to: a point light (index in Scene::lights), an area light
// (index in Scene::area_lights()), or the background (path tracer).
enum class LightKind : int32_t { Point = 0, Area = 1, Background = 2 };

struct RecordedRay {
    int32_t parent = -1;  // the ray whose hit continued by this one, -1 for a camera ray
    int32_t sample = 0;   // the sample (index in the batch) it belongs to
    int32_t depth = 0;    // bounce: 0 for the camera ray
    RayKind kind = RayKind::Camera;
    Vec3 o, d;
    float time = 0;
    Vec3 throughput;  // what its radiance is multiplied by (absorption before it excluded)
    Vec3 arriving;    // ... and at its end, absorption along it included
    // Where it ended.
    bool hit = false;
    double t = 0;
    uint32_t geom_id = 0, prim_id = 0, inst_id = 0;
    int32_t solid = -1, material = -1;
    bool front = true;
    Vec3 p, ng, ns, kd;  // the point, geometric and shading normals, textured kd
    // How its parent's BSDF sample made it (path tracer): f |cos| / pdf, pdf (0 for a
    // delta lobe), whether it went through the surface, and the roulette's survival
    // probability (1: no roulette).
    Vec3 bsdf_weight{1, 1, 1};
    double pdf = 0, roulette = 1;
    bool delta = false, transmitted = false;
    int32_t branch = 0;  // which of a rough surface's glossy rays (Whitted)
    // It ended at a point of a medium where it scattered (path tracer): t and p are that
    // point's, and hit is false.
    bool scattered = false;
};

struct RecordedShadow {
    int32_t ray = -1;  // the ray whose hit queued it
    LightKind light_kind = LightKind::Point;
    int32_t light = -1;
    Vec3 o, d;
    double tmax = 0;
    bool behind = false;  // the light is behind the surface: no shadow ray was traced
    // Whitted's single scattering: the shadow ray starts at this distance along its ray, in
    // the medium, not at the ray's hit (-1).
    double medium_t = -1;
    bool blocked = false;
    // The first surface along it (for a blocked ray the blocker, unless transparent
    // surfaces let it pass: then the first one crossed), -1 if none.
    int32_t blocker = -1, blocker_material = -1;
    double blocker_t = 0;
    Vec3 transmittance{1, 1, 1};
    // Path tracer: what it adds if it gets through (f |cos| Li / pdf times the MIS
    // weight), the light's and the BSDF's densities and the weight.
    Vec3 contribution;
    double light_pdf = 0, bsdf_pdf = 0, weight = 1;
};

struct RecordedTerm {
    int32_t ray = -1;     // the ray whose hit (or miss) added it
    int32_t shadow = -1;  // the shadow ray it came through, -1 if none
    int32_t sample = 0;
    TermKind kind = TermKind::Ambient;
    Vec3 value;         // added to the sample's radiance, exactly what the integrator added
    double weight = 1;  // an MIS weight it includes (path tracer), else 1
};

struct Recorder {
    std::vector<RecordedRay> rays;
    std::vector<RecordedShadow> shadows;
    std::vector<RecordedTerm> terms;
    std::vector<Vec3> radiance;  // each sample's radiance as the integrator left it
    std::vector<float> film;     // each sample's film x, y

    // Cursors the hooks share: the records of this bounce's rays and of the next bounce's
    // (in the order they are queued), of this bounce's shadow rays, and the ray or shadow
    // ray being handled.
    std::vector<int32_t> current, next, queued_shadows;
    int32_t at_ray = -1, at_shadow = -1;

    // Driver: a bounce starts with m rays (at depth 0 they are the camera rays of the
    // chunk whose first sample is the batch's `first`).
    template <class State>
    void begin_bounce(const Ray* r, const State* st, size_t m, int depth, size_t first) {
        if (depth == 0) {
            current.clear();
            for (size_t i = 0; i < m; ++i) {
                current.push_back((int32_t)rays.size());
                RecordedRay& x = rays.emplace_back();
                x.sample = (int32_t)(first + st[i].sample);
            }
        }
        for (size_t i = 0; i < m && i < current.size(); ++i) {
            RecordedRay& x = rays[current[i]];
            x.o = r[i].o, x.d = r[i].d, x.time = r[i].time, x.throughput = st[i].throughput, x.depth = depth;
        }
        next.clear();
        queued_shadows.clear();
    }
    // Driver: ray i of the bounce is handled next; it arrives with throughput tp and ends
    // at h: at surface s (with its textured kd and bumped normal ns), or nowhere (s null).
    void at(size_t i, const Vec3& tp, const Hit& h, const SurfaceHit* s = nullptr, const Vec3* kd = nullptr,
            const Vec3* ns = nullptr);
    // Driver: the bounce's shadow rays were traced; blocked[k] says which were stopped.
    void shadow_results(const Scene& scene, const Ray* r, size_t n, const char* blocked, const Vec3* transmittance);
    // Driver: ray i of the bounce passes through a medium first (before at(i, ...)).
    void select(size_t i) {
        at_shadow = -1;
        at_ray = i < current.size() ? current[i] : -1;
    }
    // Kernel (path tracer): the current ray scattered in a medium at distance t, point p.
    void scattered_at(double t, const Vec3& p) {
        if (at_ray < 0) return;
        RecordedRay& x = rays[at_ray];
        x.scattered = true, x.hit = false, x.t = t, x.p = p;
    }
    void at_shadow_ray(size_t k) {
        at_ray = -1;
        at_shadow = k < queued_shadows.size() ? queued_shadows[k] : -1;
    }
    void end_bounce() {
        current.swap(next);
        at_ray = at_shadow = -1;
    }
    // Driver: the chunk is traced; n samples' radiance (and film positions).
    void finish(const Vec3* L, const float* film_xy, int stride, size_t n);

    // The kernels' hooks, out of line (recorder.cpp): a render's hot loops keep only the
    // untaken branch to them, not their code.
    // Kernel: what the current ray's hit (or its current shadow ray) adds to its sample.
    void term(TermKind kind, const Vec3& value, double weight = 1.0);
    // Kernel: a shadow ray was queued by the current ray's hit (right after Lane::shadow_ray).
    RecordedShadow& shadow(LightKind kind, int32_t light);
    // Kernel: a light the current ray's hit got no shadow ray for, being behind its surface.
    void behind(LightKind kind, int32_t light, const Vec3& dir);
    // Kernel: the current ray's hit continued by a ray (right after next_rays.push()).
    RecordedRay& spawn(RayKind kind);
};

}  // namespace rt
