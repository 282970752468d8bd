#include "tracing.h"

#include <algorithm>

namespace rt {

void intersect_stream(RTCScene scene, const Ray* rays, size_t n, Hit* hits, bool coherent) {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    ctx.flags = coherent ? RTC_INTERSECT_CONTEXT_FLAG_COHERENT : RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
    alignas(64) RTCRayHit16 rh;
    alignas(64) int valid[16];
    for (size_t base = 0; base < n; base += 16) {
        size_t m = std::min<size_t>(16, n - base);
        for (size_t i = 0; i < 16; ++i) {
            if (i < m) {
                const Ray& r = rays[base + i];
                rh.ray.org_x[i] = (float)r.o.x; rh.ray.org_y[i] = (float)r.o.y; rh.ray.org_z[i] = (float)r.o.z;
                rh.ray.dir_x[i] = (float)r.d.x; rh.ray.dir_y[i] = (float)r.d.y; rh.ray.dir_z[i] = (float)r.d.z;
                rh.ray.tnear[i] = 0.0f;
                rh.ray.tfar[i] = (float)r.tmax;
                valid[i] = -1;
            } else {
                // Inactive lanes still get finite values: Embree's coherent traversal reads
                // every lane, and stack garbage there (NaN, inf) made it loop forever.
                rh.ray.org_x[i] = rh.ray.org_y[i] = rh.ray.org_z[i] = 0.0f;
                rh.ray.dir_x[i] = rh.ray.dir_y[i] = 0.0f; rh.ray.dir_z[i] = 1.0f;
                rh.ray.tnear[i] = 0.0f; rh.ray.tfar[i] = -1.0f;
                valid[i] = 0;
            }
            rh.ray.time[i] = 0.0f;
            rh.ray.mask[i] = 0xffffffffu;
            rh.ray.id[i] = (unsigned)i;
            rh.ray.flags[i] = 0;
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
        for (size_t i = 0; i < 16; ++i) {
            if (i < m) {
                const Ray& r = rays[base + i];
                r16.org_x[i] = (float)r.o.x; r16.org_y[i] = (float)r.o.y; r16.org_z[i] = (float)r.o.z;
                r16.dir_x[i] = (float)r.d.x; r16.dir_y[i] = (float)r.d.y; r16.dir_z[i] = (float)r.d.z;
                r16.tnear[i] = 0.0f;
                r16.tfar[i] = (float)r.tmax;
                valid[i] = -1;
            } else {
                r16.org_x[i] = r16.org_y[i] = r16.org_z[i] = 0.0f;
                r16.dir_x[i] = r16.dir_y[i] = 0.0f; r16.dir_z[i] = 1.0f;
                r16.tnear[i] = 0.0f; r16.tfar[i] = -1.0f;
                valid[i] = 0;
            }
            r16.time[i] = 0.0f;
            r16.mask[i] = 0xffffffffu;
            r16.id[i] = (unsigned)i;
            r16.flags[i] = 0;
        }
        rtcOccluded16(valid, scene, &ctx, &r16);
        // Embree sets tfar to -inf for occluded rays.
        for (size_t i = 0; i < m; ++i) occluded[base + i] = r16.tfar[i] < 0.0f;
    }
}

}  // namespace rt
