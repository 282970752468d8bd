// Works chunk by chunk over the samples: each chunk's rays go to Embree as a stream
// (packets of 16) one bounce at a time, which is what makes packets usable in a recursive
// tracer: the recursion "colour = local + reflect * colour(reflected ray)" is linear, so
// each ray carries its throughput and adds what it finds straight into its sample.
#include "integrators/whitted.h"

#include <atomic>
#include <vector>

#include "lights/sphere_light.h"
#include "parallel.h"
#include "shading/phong.h"

namespace rt {

namespace {

constexpr size_t kChunk = 256;  // samples a work item: 16 packets of primary rays

struct PathState {
    Vec3 throughput;
    uint32_t sample;  // index within the chunk
};

// A lit point waiting for its shadow rays: shading is done only for the unblocked ones.
struct ShadePoint {
    Vec3 origin;      // hit point moved off the surface
    Vec3 ns, v;       // shading normal, unit vector to the viewer
    Vec3 throughput;
    int32_t material;
    uint32_t sample;
};

struct ShadowQuery {
    uint32_t point;   // index into the chunk's ShadePoints
    uint32_t light;
    double distance;  // from the point to the light
    double weight;    // 1, or 1/samples for one of a spherical light's shadow rays
};

// Start a ray off a surface far enough that float rounding of the hit point cannot put it
// back behind the surface: the error of a hit point grows with its coordinates and with
// the distance travelled, so the offset is relative to both.
inline double surface_epsilon(const Vec3& p, double t) { return 1e-5 * std::max(max_abs(p), t) + 1e-12; }

// A reusable array with a count. Appending is a store and an increment: the hot loops
// below ran measurably faster than with std::vector::push_back and its capacity checks.
template <class T>
struct Stream {
    std::vector<T> items;
    size_t size = 0;
    void reset(size_t capacity) {
        if (items.size() < capacity) items.resize(capacity);
        size = 0;
    }
    T& push() { return items[size++]; }
    T& operator[](size_t i) { return items[i]; }
    T* data() { return items.data(); }
};

// What one thread reuses from chunk to chunk. Cache-line aligned so that neighbouring
// workers in the vector below never share a line.
struct alignas(64) Worker {
    Stream<Ray> rays, next_rays, shadow_rays;
    Stream<PathState> state, next_state;
    Stream<ShadePoint> points;
    Stream<ShadowQuery> shadow;
    std::vector<Hit> hits;
    std::vector<char> blocked;
    RayCounts counts;
};

inline void write_miss_aov(float* a) {
    for (int k = 0; k < kAovFloats - 1; ++k) a[k] = 0;
    a[kAovFloats - 1] = INFINITY;
}

inline void write_hit_aov(float* a, const Material& mat, const SurfaceHit& s, const Hit& h) {
    a[0] = (float)mat.kd.x, a[1] = (float)mat.kd.y, a[2] = (float)mat.kd.z;
    a[3] = (float)s.ns.x, a[4] = (float)s.ns.y, a[5] = (float)s.ns.z;
    a[6] = h.t;
}

}  // namespace

Vec3 background(const WhittedSettings& s, const Camera& c, const Vec3& d) {
    if (s.environment.present()) return s.environment.lookup(d);
    double t = 0.5 * (dot(d, c.up) + 1.0);
    return s.background_bottom * (1.0 - t) + s.background_top * t;
}

RayCounts render_whitted(const Scene& scene, const Camera& camera, const SampleBatch& samples,
                         const WhittedSettings& settings, float* radiance_out, float* aov_out) {
    const size_t count = samples.count;
    int threads = resolve_threads(settings.threads);
    std::vector<Worker> workers(threads);
    size_t chunks = (count + kChunk - 1) / kChunk;
    RTCScene rtc = scene.handle();
    // Shadow rays a lit point may need (a spherical light takes `samples` of them), and
    // each light's first sampler dimension pair within a bounce: the dimensions of light li,
    // shadow ray k, bounce depth are 8 + 2 (depth * light_rays + first_ray[li] + k) and +1.
    size_t light_rays = 0;
    std::vector<uint32_t> first_ray;
    for (const PointLight& l : scene.lights) {
        first_ray.push_back((uint32_t)light_rays);
        light_rays += l.radius > 0 ? (size_t)l.samples : 1;
    }

    parallel_for(chunks, threads, [&](size_t chunk, int w) {
        Worker& wk = workers[w];
        size_t begin = chunk * kChunk, n = std::min(kChunk, count - begin);
        Vec3 L[kChunk];
        const size_t lights = scene.lights.size();
        wk.rays.reset(kChunk);
        wk.state.reset(kChunk);
        for (size_t i = 0; i < n; ++i) {
            const float* f = samples.film + (size_t)samples.stride * (begin + i);
            double lu = samples.stride >= 4 ? f[2] : 0.5, lv = samples.stride >= 4 ? f[3] : 0.5;
            L[i] = {0, 0, 0};
            if (aov_out) write_miss_aov(aov_out + kAovFloats * (begin + i));
            Ray r;
            if (!camera.generate(f[0], f[1], lu, lv, r)) continue;  // outside a fisheye's circle
            wk.rays.push() = r;
            wk.state.push() = {{1, 1, 1}, (uint32_t)i};
        }
        wk.counts.primary += wk.rays.size;
        for (int depth = 0; wk.rays.size > 0; ++depth) {
            size_t m = wk.rays.size;
            if (depth > 0) wk.counts.secondary += m;
            if (wk.hits.size() < m) wk.hits.resize(m);
            intersect_stream(rtc, wk.rays.data(), m, wk.hits.data(), depth == 0);
            wk.next_rays.reset(kChunk);
            wk.next_state.reset(kChunk);
            wk.shadow_rays.reset(kChunk * light_rays);
            wk.shadow.reset(kChunk * light_rays);
            wk.points.reset(kChunk);
            for (size_t i = 0; i < m; ++i) {
                const Ray& ray = wk.rays[i];
                const PathState& st = wk.state[i];
                const Hit& h = wk.hits[i];
                if (!h.hit()) {
                    L[st.sample] += st.throughput * background(settings, camera, ray.d);
                    continue;
                }
                SurfaceHit s = scene.surface(ray, h);
                const Material& mat = scene.materials[s.material];
                if (aov_out && depth == 0) write_hit_aov(aov_out + kAovFloats * (begin + st.sample), mat, s, h);
                L[st.sample] += st.throughput * mat.kd * settings.ambient;
                double eps = surface_epsilon(s.p, h.t);
                Vec3 origin = s.p + s.ng * eps;
                uint32_t point = (uint32_t)wk.points.size;
                wk.points.push() = {origin, s.ns, -ray.d, st.throughput, s.material, st.sample};
                // Lights behind the surface get no shadow ray.
                for (uint32_t li = 0; li < lights; ++li) {
                    const PointLight& light = scene.lights[li];
                    Vec3 to = light.position - origin;
                    double dist = length(to);
                    if (!(dist > 0)) continue;
                    if (light.radius > 0 && dist > light.radius) {
                        // A spherical light: `samples` shadow rays into the cone it fills, each
                        // direction from the sampler's dimensions for this (pixel, sample).
                        size_t g = begin + st.sample;
                        uint32_t pixel = samples.ids ? samples.ids[2 * g] : (uint32_t)g;
                        uint32_t index = samples.ids ? samples.ids[2 * g + 1] : 0;
                        for (int k = 0; k < light.samples; ++k) {
                            uint32_t dim = 8 + 2 * (uint32_t)((size_t)depth * light_rays + first_ray[li] + k);
                            float u1, u2;
                            sample_pair(settings.sampler, settings.seed, pixel, index, dim, u1, u2);
                            ConeSample c = sample_sphere_cone(to, dist, light.radius, u1, u2);
                            if (dot(s.ns, c.dir) <= 0) continue;
                            wk.shadow_rays.push() = {origin, c.dir, c.dist * (1.0 - 1e-7)};
                            wk.shadow.push() = {point, li, dist, 1.0 / light.samples};
                        }
                        continue;
                    }
                    Vec3 l = to / dist;
                    if (dot(s.ns, l) <= 0) continue;
                    // Stop just short of the light, which is not geometry but must not be passed.
                    wk.shadow_rays.push() = {origin, l, dist * (1.0 - 1e-7)};
                    wk.shadow.push() = {point, li, dist, 1.0};
                }
                if (depth < settings.max_depth && max_component(mat.reflect) > 0) {
                    Vec3 tp = st.throughput * mat.reflect;
                    if (max_component(tp) >= settings.min_throughput) {
                        Vec3 r = normalize(reflect(ray.d, s.ns));
                        // A shading normal can mirror a ray below the real surface; use the face.
                        if (dot(r, s.ng) <= 0) r = normalize(reflect(ray.d, s.ng));
                        wk.next_rays.push() = {origin, r, INFINITY};
                        wk.next_state.push() = {tp, st.sample};
                    }
                }
            }
            size_t ns = wk.shadow_rays.size;
            if (ns) {
                if (wk.blocked.size() < ns) wk.blocked.resize(ns);
                occluded_stream(rtc, wk.shadow_rays.data(), ns, reinterpret_cast<bool*>(wk.blocked.data()));
                for (size_t k = 0; k < ns; ++k) {
                    if (wk.blocked[k]) continue;
                    const ShadowQuery& q = wk.shadow[k];
                    const ShadePoint& pt = wk.points[q.point];
                    const PointLight& light = scene.lights[q.light];
                    Vec3 c = phong(scene.materials[pt.material], pt.ns, wk.shadow_rays[k].d, pt.v) * light.colour *
                             light.attenuation(q.distance);
                    L[pt.sample] += c * pt.throughput * q.weight;
                }
                wk.counts.shadow += ns;
            }
            std::swap(wk.rays, wk.next_rays);
            std::swap(wk.state, wk.next_state);
        }
        for (size_t i = 0; i < n; ++i) {
            float* out = radiance_out + 3 * (begin + i);
            out[0] = (float)L[i].x;
            out[1] = (float)L[i].y;
            out[2] = (float)L[i].z;
        }
    });

    RayCounts total;
    for (const Worker& wk : workers) {
        total.primary += wk.counts.primary;
        total.shadow += wk.counts.shadow;
        total.secondary += wk.counts.secondary;
    }
    return total;
}

}  // namespace rt
