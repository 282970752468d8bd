#include "tracing.h"

#include <algorithm>

namespace rt {

namespace {

// Loads rays[0..m) into the lanes of a 16-wide packet; the other lanes are inactive. A ray
// that is not finite in float (an origin beyond 3.4e38, a NaN from a degenerate scene) is
// inactive too: Embree asserts on such rays and aborts the process. It misses (closest
// hits), and counts as blocked (shadows: inactive lanes keep tfar = -1).
void load_packet(RTCRay16& p, int* valid, const Ray* rays, size_t m) {
    for (size_t i = 0; i < 16; ++i) {
        bool ok = false;
        if (i < m) {
            const Ray& r = rays[i];
            p.org_x[i] = (float)r.o.x;
            p.org_y[i] = (float)r.o.y;
            p.org_z[i] = (float)r.o.z;
            p.dir_x[i] = (float)r.d.x;
            p.dir_y[i] = (float)r.d.y;
            p.dir_z[i] = (float)r.d.z;
            p.tfar[i] = (float)r.tmax;
            ok = std::isfinite(p.org_x[i] + p.org_y[i] + p.org_z[i] + p.dir_x[i] + p.dir_y[i] + p.dir_z[i]) &&
                 !std::isnan(p.tfar[i]);
        }
        if (ok) {
            valid[i] = -1;
        } else {
            // Inactive lanes still get finite values: Embree reads every lane, and stack
            // garbage there (NaN, inf) is asking for trouble.
            p.org_x[i] = p.org_y[i] = p.org_z[i] = 0.0f;
            p.dir_x[i] = p.dir_y[i] = 0.0f;
            p.dir_z[i] = 1.0f;
            p.tfar[i] = -1.0f;
            valid[i] = 0;
        }
        p.tnear[i] = 0.0f;
        p.time[i] = i < m ? rays[i].time : 0.0f;
        p.mask[i] = 0xffffffffu;
        p.id[i] = (unsigned)i;
        p.flags[i] = 0;
    }
}

}  // namespace

void intersect_stream(RTCScene scene, const Ray* rays, size_t n, Hit* hits, bool coherent) {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    ctx.flags = coherent ? RTC_INTERSECT_CONTEXT_FLAG_COHERENT : RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
    alignas(64) RTCRayHit16 rh;
    alignas(64) int valid[16];
    for (size_t base = 0; base < n; base += 16) {
        size_t m = std::min<size_t>(16, n - base);
        load_packet(rh.ray, valid, rays + base, m);
        for (size_t i = 0; i < 16; ++i) {
            rh.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
            rh.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
        }
        rtcIntersect16(valid, scene, &ctx, &rh);
        for (size_t i = 0; i < m; ++i) {
            Hit& h = hits[base + i];
            h.geom_id = rh.hit.geomID[i];
            h.inst_id = rh.hit.instID[0][i];
            h.prim_id = rh.hit.primID[i];
            h.t = rh.ray.tfar[i];
            h.u = rh.hit.u[i];
            h.v = rh.hit.v[i];
            h.ng = Vec3(rh.hit.Ng_x[i], rh.hit.Ng_y[i], rh.hit.Ng_z[i]);
        }
    }
}

void occluded_stream(RTCScene scene, const Ray* rays, size_t n, bool* occluded) {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    // Left incoherent on purpose: Embree 3.13.5's coherent occlusion packets hung (an endless
    // traversal loop) on the 1M-triangle benchmark mesh, and gained nothing measurable.
    alignas(64) RTCRay16 r16;
    alignas(64) int valid[16];
    for (size_t base = 0; base < n; base += 16) {
        size_t m = std::min<size_t>(16, n - base);
        load_packet(r16, valid, rays + base, m);
        rtcOccluded16(valid, scene, &ctx, &r16);
        // Embree sets tfar to -inf for occluded rays.
        for (size_t i = 0; i < m; ++i) occluded[base + i] = r16.tfar[i] < 0.0f;
    }
}

}  // namespace rt
