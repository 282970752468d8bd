#include "shapes/analytic.h"

#include "shapes/box.h"
#include "shapes/sphere.h"

namespace rt {

bool intersect_prim(const AnalyticPrim& prim, const Vec3& o, const Vec3& d, double tmin, double tmax, double& t,
                    Vec3& n) {
    switch (prim.kind) {
        case ShapeKind::Sphere: return intersect_unit_sphere(o, d, tmin, tmax, t, n);
        case ShapeKind::Box: return intersect_unit_box(o, d, tmin, tmax, t, n);
    }
    return false;
}

void surface_params(ShapeKind kind, const Vec3& p, const Vec3& n, double& u, double& v, Vec3& dpdu, Vec3& dpdv) {
    switch (kind) {
        case ShapeKind::Sphere: sphere_uv(p, u, v, dpdu, dpdv); return;
        case ShapeKind::Box: box_uv(p, n, u, v, dpdu, dpdv); return;
    }
}

namespace {

void bounds_fn(const RTCBoundsFunctionArguments* args) {
    auto& prims = *static_cast<const std::vector<AnalyticPrim>*>(args->geometryUserPtr);
    const AnalyticPrim& p = prims[args->primID];
    Vec3 lo = p.kind == ShapeKind::Sphere ? Vec3(-1, -1, -1) : Vec3(0, 0, 0);
    Vec3 hi(1, 1, 1);
    Bounds3 b = transform_bounds(p.world_from_object, lo, hi);
    // Widen by a relative margin so float rounding never clips a hit off the box.
    double pad = 1e-6 * std::max(max_abs(b.lo), max_abs(b.hi));
    args->bounds_o->lower_x = (float)(b.lo.x - pad);
    args->bounds_o->lower_y = (float)(b.lo.y - pad);
    args->bounds_o->lower_z = (float)(b.lo.z - pad);
    args->bounds_o->upper_x = (float)(b.hi.x + pad);
    args->bounds_o->upper_y = (float)(b.hi.y + pad);
    args->bounds_o->upper_z = (float)(b.hi.z + pad);
}

// Ray of lane i of an N-wide Embree ray block, moved into the primitive's object frame.
inline void object_ray(const AnalyticPrim& p, RTCRayN* ray, unsigned N, unsigned i, Vec3& o, Vec3& d) {
    Vec3 ow(RTCRayN_org_x(ray, N, i), RTCRayN_org_y(ray, N, i), RTCRayN_org_z(ray, N, i));
    Vec3 dw(RTCRayN_dir_x(ray, N, i), RTCRayN_dir_y(ray, N, i), RTCRayN_dir_z(ray, N, i));
    o = p.object_from_world.point(ow);
    d = p.object_from_world.vector(dw);
}

void intersect_fn(const RTCIntersectFunctionNArguments* args) {
    auto& prims = *static_cast<const std::vector<AnalyticPrim>*>(args->geometryUserPtr);
    const AnalyticPrim& p = prims[args->primID];
    RTCRayN* ray = RTCRayHitN_RayN(args->rayhit, args->N);
    RTCHitN* hit = RTCRayHitN_HitN(args->rayhit, args->N);
    for (unsigned i = 0; i < args->N; ++i) {
        if (args->valid[i] != -1) continue;
        Vec3 o, d, n;
        object_ray(p, ray, args->N, i, o, d);
        double t;
        if (!intersect_prim(p, o, d, RTCRayN_tnear(ray, args->N, i), RTCRayN_tfar(ray, args->N, i), t, n)) continue;
        Vec3 nw = world_normal(p, n);
        RTCRayN_tfar(ray, args->N, i) = (float)t;
        RTCHitN_Ng_x(hit, args->N, i) = (float)nw.x;
        RTCHitN_Ng_y(hit, args->N, i) = (float)nw.y;
        RTCHitN_Ng_z(hit, args->N, i) = (float)nw.z;
        RTCHitN_u(hit, args->N, i) = 0.0f;
        RTCHitN_v(hit, args->N, i) = 0.0f;
        RTCHitN_primID(hit, args->N, i) = args->primID;
        RTCHitN_geomID(hit, args->N, i) = args->geomID;
        RTCHitN_instID(hit, args->N, i, 0) = args->context->instID[0];
    }
}

void occluded_fn(const RTCOccludedFunctionNArguments* args) {
    auto& prims = *static_cast<const std::vector<AnalyticPrim>*>(args->geometryUserPtr);
    const AnalyticPrim& p = prims[args->primID];
    for (unsigned i = 0; i < args->N; ++i) {
        if (args->valid[i] != -1) continue;
        Vec3 o, d, n;
        object_ray(p, args->ray, args->N, i, o, d);
        double t;
        if (intersect_prim(p, o, d, RTCRayN_tnear(args->ray, args->N, i), RTCRayN_tfar(args->ray, args->N, i), t, n))
            RTCRayN_tfar(args->ray, args->N, i) = -INFINITY;
    }
}

}  // namespace

RTCGeometry make_analytic_geometry(RTCDevice device, const std::vector<AnalyticPrim>& prims) {
    RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_USER);
    rtcSetGeometryUserPrimitiveCount(g, (unsigned)prims.size());
    rtcSetGeometryUserData(g, (void*)&prims);
    rtcSetGeometryBoundsFunction(g, bounds_fn, nullptr);
    rtcSetGeometryIntersectFunction(g, intersect_fn);
    rtcSetGeometryOccludedFunction(g, occluded_fn);
    rtcCommitGeometry(g);
    return g;
}

}  // namespace rt
