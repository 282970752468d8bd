// What the integrators and their driver (integrators/driver.h) share: the samples a batch
// is given, the media a ray is inside and its crossing of an index-matched boundary, the
// offset that starts a ray off a surface, the texture footprint of a ray cone, the textured
// diffuse colour and bumped normal, AOV records, and a reusable array for the ray streams.
#pragma once
#include <cmath>
#include <cstdint>
#include <type_traits>
#include <vector>

#include "cameras/camera.h"
#include "sampling/camera_samples.h"
#include "scene.h"
#include "shading/bump.h"
#include "textures/texture.h"
#include "tracing.h"

namespace rt {

// Primary-hit AOVs, kAovFloats a sample: albedo (kd) RGB, shading normal xyz (world),
// distance along the ray; zeros and an infinite distance where the ray leaves the scene.
constexpr int kAovFloats = 7;

// What the core is given per sample. film holds `stride` floats a sample: film x, y
// (pixels), then with stride 5 lens u, v and time (a stride of 2 means the lens centre,
// time 0). ids, when given, holds (pixel, sample index) pairs: with the seed they name
// the sample to sample_value for any further dimension. Or, with `generate`, the core
// makes the samples itself, chunk by chunk (camera_samples_range), and maps their time
// onto [shutter_open, shutter_close] as raytracer/sampling/samplers.py's shutter_time does.
struct SampleBatch {
    const float* film = nullptr;
    int stride = 2;
    const uint32_t* ids = nullptr;
    size_t count = 0;
    const CameraSampleRequest* generate = nullptr;
    double shutter_open = 0, shutter_close = 0;
};

// Where the driver puts a camera render's results, sample by sample (null: not wanted).
struct Recorder;
struct SampleOutputs {
    float* radiance = nullptr;  // 3 floats a sample
    float* aov = nullptr;       // kAovFloats a sample
    float* film = nullptr;      // film x, y (2 floats a sample): where a sample the core made lies
    // The ray tree of every sample (integrators/recorder.h, rt explain): one thread, a
    // few samples. Null in a render.
    Recorder* recorder = nullptr;
};

struct RayCounts {
    uint64_t primary = 0, shadow = 0, secondary = 0;
    uint64_t total() const { return primary + shadow + secondary; }
};

// The transparent solids a ray is inside, innermost last: which solid (SurfaceHit::solid)
// and the material it was entered through, which gives the ior inside and the absorption
// along the ray. Entering a solid pushes it, leaving pops it. A CSG solid is one solid: a
// ray may enter a glass lens through one leaf's surface and leave through another's.
// Deeper nesting than kMaxMedia forgets the outermost solids.
constexpr int kMaxMedia = 4;
struct MediumStack {
    struct Entry {
        int32_t solid, material;
    };
    Entry media[kMaxMedia];
    int32_t count = 0;
    // Material of the innermost medium, -1 outside everything.
    int32_t top() const { return count ? media[count - 1].material : -1; }
    // The innermost solid, -1 outside everything (a density grid's box is its: Scene::placed_grid).
    int32_t top_solid() const { return count ? media[count - 1].solid : -1; }
    void push(int32_t solid, int32_t material) {
        if (count == kMaxMedia) {
            for (int i = 1; i < kMaxMedia; ++i) media[i - 1] = media[i];
            --count;
        }
        media[count++] = {solid, material};
    }
    // Leaving `solid`: drop its innermost entry and return the material it was entered
    // through (-1 if the ray started inside it, e.g. a camera inside glass).
    int32_t leave(int32_t solid) {
        for (int i = count - 1; i >= 0; --i)
            if (media[i].solid == solid) {
                int32_t m = media[i].material;
                for (int j = i + 1; j < count; ++j) media[j - 1] = media[j];
                --count;
                return m;
            }
        return -1;
    }
};

// exp(-sigma t) per channel; a channel with no absorption stays 1 even for t = inf.
inline Vec3 beer_lambert(const Vec3& sigma, double t) {
    auto f = [t](double s) { return s > 0 ? std::exp(-s * t) : 1.0; };
    return {f(sigma.x), f(sigma.y), f(sigma.z)};
}

// Start a ray off a surface far enough that float rounding of the hit point cannot put it
// back behind the surface: the error of a hit point grows with its coordinates and with
// the distance travelled, so the offset is relative to both.
inline double surface_epsilon(const Vec3& p, double t) { return 1e-5 * std::max(max_abs(p), t) + 1e-12; }

// The shadow ray of a light sample at distance `dist` along unit `dir` from the shading
// point p, leaving from o (p, or p off its surface): aimed at the sample point itself from
// o (not parallel to dir, which from an offset origin would meet a grazing emitter's own
// surface before the point), and stopping short of it; a sample at infinity (the
// background) keeps dir. tmax <= 0: no ray.
inline void aim_shadow_ray(const Vec3& p, const Vec3& o, const Vec3& dir, double dist, Vec3& d, double& tmax) {
    d = dir;
    tmax = dist;
    if (!std::isfinite(dist)) return;
    const Vec3 y = p + dir * dist, to = y - o;
    const double len = length(to);
    d = to / len;
    tmax = len - 2.0 * surface_epsilon(y, dist);
}

// The ior of medium material m (-1: outside everything, air).
inline double medium_ior(const Scene& scene, int32_t m) { return m < 0 ? 1.0 : scene.materials[m].ior; }

// Crossing the transparent surface s of material mat from inside `media`: the indices of
// refraction on the near side (eta_i) and the far side (eta_t), and the media a ray that goes
// through is inside. Entering: from the medium we are in into this solid. Leaving: from this
// solid into the one around it once this one is popped.
inline MediumStack cross_interface(const Scene& scene, const MediumStack& media, const SurfaceHit& s,
                                   const Material& mat, double& eta_i, double& eta_t) {
    MediumStack after = media;
    if (s.front) {
        eta_i = medium_ior(scene, media.top());
        eta_t = mat.ior;
        after.push(s.solid, s.material);
    } else {
        int32_t entered = after.leave(s.solid);
        eta_i = entered >= 0 ? scene.materials[entered].ior : mat.ior;
        eta_t = medium_ior(scene, after.top());
    }
    return after;
}

// Index-matched boundaries a path may cross between two of its vertices; beyond, it ends
// (a ray stuck on a boundary would otherwise never leave it).
constexpr int kMaxBoundaryCrossings = 64;

// Through the index-matched boundary at vertex v (integrators/driver.h's Vertex): the same
// ray, from just beyond it, in the media on its far side, pushed onto lane ln's next
// bounce; what the path carries (its depth, the vertex its MIS weights refer to) is
// unchanged. Returns the new state, or null past kMaxBoundaryCrossings (no ray).
template <class LaneT, class VertexT>
auto push_crossing(const Scene& scene, LaneT& ln, const VertexT& v)
    -> std::remove_cv_t<std::remove_reference_t<decltype(v.st)>>* {
    const auto& st = v.st;
    if (st.crossed >= kMaxBoundaryCrossings) return nullptr;
    double eta_i, eta_t;
    const MediumStack after = cross_interface(scene, st.media, v.s, v.mat, eta_i, eta_t);
    const double eps = surface_epsilon(v.s.p, v.hit.t);
    Ray& nr = ln.next_rays.push();
    nr.o = v.s.p - v.s.ng * eps, nr.d = v.ray.d, nr.tmax = INFINITY, nr.time = v.ray.time;
    auto& nx = ln.next_state.push();
    nx = st;
    nx.throughput = v.tp;
    nx.cone_width = v.cone;
    nx.media = after;
    ++nx.crossed;
    return &nx;
}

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
    void pop() { --size; }
    T& operator[](size_t i) { return items[i]; }
    T* data() { return items.data(); }
};

// A chunk's radiance, n samples, into the float32 output (3 floats a sample).
inline void store_radiance(const Vec3* L, size_t n, float* out) {
    for (size_t i = 0; i < n; ++i) {
        out[3 * i] = (float)L[i].x;
        out[3 * i + 1] = (float)L[i].y;
        out[3 * i + 2] = (float)L[i].z;
    }
}

// The rays the workers traced, summed.
template <class Workers>
RayCounts total_counts(const Workers& workers) {
    RayCounts total;
    for (const auto& wk : workers) {
        total.primary += wk.counts.primary;
        total.shadow += wk.counts.shadow;
        total.secondary += wk.counts.secondary;
    }
    return total;
}

inline void write_miss_aov(float* a) {
    for (int k = 0; k < kAovFloats - 1; ++k) a[k] = 0;
    a[kAovFloats - 1] = INFINITY;
}

// Albedo is the diffuse colour after textures, the normal the shading normal after bumps.
inline void write_hit_aov(float* a, const Vec3& kd, const Vec3& ns, const Hit& h) {
    a[0] = (float)kd.x, a[1] = (float)kd.y, a[2] = (float)kd.z;
    a[3] = (float)ns.x, a[4] = (float)ns.y, a[5] = (float)ns.z;
    a[6] = h.t;
}

// Ray cones (Akenine-Moller et al. 2021): a primary ray's cone grows by one pixel's angle
// per unit distance, its width at a hit is the width it left with plus this spread times
// the distance. Mirror and refraction bounces keep the spread (the surfaces are treated as
// locally flat), so the width keeps growing with the distance travelled. 0: no filtering.
inline double cone_spread(const Camera& camera, bool texture_filtering) {
    return texture_filtering ? 2.0 * camera.tan_half_fovy / camera.height : 0.0;
}

// The ray cone's footprint at a hit: an ellipse whose short axis is the cone width and
// whose long axis, width / cos(incidence), lies along the ray's direction projected on
// the surface; that axis is also given in uv (least squares through dp/du, dp/dv).
inline TextureQuery footprint_query(const SurfaceHit& s, const Vec3& d, double cone) {
    double cos_i = std::max(std::fabs(dot(d, s.ng)), 1e-4);
    TextureQuery q{s.u, s.v, s.p_obj, s.p, cone / cos_i, length(cross(s.dpdu, s.dpdv))};
    Vec3 along = d - s.ng * dot(d, s.ng);
    double a = dot(s.dpdu, s.dpdu), b = dot(s.dpdu, s.dpdv), c = dot(s.dpdv, s.dpdv), det = a * c - b * b;
    if (cone > 0 && dot(along, along) > 1e-12 && det > 0) {
        Vec3 axis = normalize(along) * q.footprint;
        double r1 = dot(s.dpdu, axis), r2 = dot(s.dpdv, axis);
        q.minor = cone;
        q.axis_du = (c * r1 - b * r2) / det;
        q.axis_dv = (a * r2 - b * r1) / det;
    }
    return q;
}

// The diffuse colour after the material's texture and the shading normal after its bump
// or normal map, at hit s of a ray along d whose cone is `cone` wide there.
inline void textured_surface(const Scene& scene, const Material& mat, const SurfaceHit& s, const Vec3& d, double cone,
                             Vec3& kd, Vec3& ns) {
    kd = mat.kd;
    ns = s.ns;
    if (mat.texture < 0 && mat.bump < 0) return;
    TextureQuery q = footprint_query(s, d, cone);
    if (mat.texture >= 0) kd = kd * evaluate(scene.textures[mat.texture], q);
    if (mat.bump >= 0) {
        const Texture& bt = scene.textures[mat.bump];
        // Bumps displace along the outward normal, whichever side the ray is on.
        Vec3 n_out = s.front ? ns : -ns;
        Vec3 b = bump_normal(bt, mat.bump_strength, n_out, s.dpdu, s.dpdv, s.u, s.v, mip_level(bt, q));
        ns = s.front ? b : -b;
    }
}

}  // namespace rt
