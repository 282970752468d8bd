#include "shapes/analytic.h"

#include "csg/csg.h"
#include "shapes/sphere_pair.h"

namespace rt {

AnalyticSet::AnalyticSet() = default;
AnalyticSet::~AnalyticSet() = default;

int shape_param_count(ShapeKind kind) {
    return with_shape(
        kind, [](auto s) { return (int)decltype(s)::params.size(); }, [] { return 0; });
}

int shape_params_length(ShapeKind kind, const double* q) {
    return with_shape(
        kind, [&](auto s) { return decltype(s)::param_count(q); }, [] { return 0; });
}

bool shape_is_solid(ShapeKind kind) {
    return with_shape(
        kind, [](auto s) { return decltype(s)::solid; }, [] { return false; });
}

bool intersect_prim(const AnalyticSet& set, const AnalyticPrim& prim, const Vec3& o, const Vec3& d, double tmin,
                    double tmax, double& t, Vec3& n, SubHit& sub) {
    if (prim.kind == ShapeKind::Csg) return csg_intersect(*set.csg[prim.data], o, d, tmin, tmax, t, n, sub);
    const double* q = set.params_of(prim);
    return with_shape(
        prim.kind, [&](auto s) { return decltype(s)::intersect(q, o, d, tmin, tmax, t, n); }, [] { return false; });
}

void surface_params(ShapeKind kind, const double* q, const Vec3& p, const Vec3& n, double& u, double& v, Vec3& dpdu,
                    Vec3& dpdv) {
    // A CSG solid's leaf has its own parameterisation (scene.cpp), a mesh its own.
    with_shape(
        kind, [&](auto s) { decltype(s)::uv(q, p, n, u, v, dpdu, dpdv); }, [] {});
}

void shape_object_bounds(ShapeKind kind, const double* q, Vec3& lo, Vec3& hi) {
    with_shape(
        kind, [&](auto s) { decltype(s)::bounds(q, lo, hi); }, [] {});
}

namespace {

// The object box a primitive's world bounds come from.
void object_box(const AnalyticSet& set, const AnalyticPrim& p, Vec3& lo, Vec3& hi) {
    if (p.kind == ShapeKind::Csg) {
        lo = set.csg[p.data]->bounds.lo;
        hi = set.csg[p.data]->bounds.hi;
    } else {
        shape_object_bounds(p.kind, set.params_of(p), lo, hi);
    }
}

// World bounds: the shape's own (shapes/shape.h: exact for the round shapes), a CSG
// solid's box in the world.
Bounds3 world_bounds(const AnalyticSet& set, const AnalyticPrim& p, const Affine& a) {
    return with_shape(
        p.kind, [&](auto s) { return decltype(s)::world_bounds(set.params_of(p), a); },
        [&] {
            Vec3 lo, hi;
            object_box(set, p, lo, hi);
            return transform_bounds(a, lo, hi);
        });
}

// A moving primitive gets one static box holding it over the whole shutter (the BVH is
// not a motion BVH, so static scenes trace as before). With motion/motion.h's M(u), a point p of the
// object box is at T(u) + R(u) (S(u) p + shift(u)): without rotation that is affine in u, so the
// boxes at the two ends hold it. With rotation, the boxes at kSteps + 1 evenly spaced
// fractions are united, and over a step of angle a the point strays at most 2 a |S(u) p + shift(u)|
// from the segment between its two ends (R(u) x - R(u_i) x is at most a |x| long), so the
// union is padded by that. |S(u) p + shift(u)| is convex in u and p: its most is at a box corner at
// an end of the shutter. A motion of several segments (keyframes) is sampled the same way, a
// segment at a time: the samples include every segment's ends, and the pad is the largest
// segment's turn a sample; the reach is taken over every step.
Bounds3 moving_bounds(const AnalyticSet& set, const AnalyticPrim& p) {
    constexpr int kSteps = 64;
    const Motion& mo = set.motions[p.motion];
    const int segments = int(mo.segments());
    int steps = (mo.angle > 0 ? std::max(1, kSteps / segments) : 1) * segments;
    Bounds3 b;
    for (int k = 0; k <= steps; ++k) {
        Bounds3 bk = world_bounds(set, p, mo.at((double)k / steps));
        b.extend(bk.lo);
        b.extend(bk.hi);
    }
    if (mo.angle > 0) {
        Vec3 lo, hi;
        object_box(set, p, lo, hi);
        double reach = 0;
        for (const Decomposition& d : mo.steps)
            for (int i = 0; i < 8; ++i) {
                Vec3 c((i & 1) ? hi.x : lo.x, (i & 2) ? hi.y : lo.y, (i & 4) ? hi.z : lo.z);
                reach = std::max(reach, length(d.scaled(c)));
            }
        double pad = 2 * (mo.angle / (steps / segments)) * reach;
        b.lo = b.lo - Vec3(pad, pad, pad);
        b.hi = b.hi + Vec3(pad, pad, pad);
    }
    return b;
}

void bounds_fn(const RTCBoundsFunctionArguments* args) {
    auto& set = *static_cast<const AnalyticSet*>(args->geometryUserPtr);
    const AnalyticPrim& prim = set.prims[args->primID];
    Bounds3 b = prim.motion < 0 ? world_bounds(set, prim, prim.world_from_object) : moving_bounds(set, prim);
    // Widen by a relative margin so float rounding never clips a hit off the box.
    double pad = 1e-6 * std::max(max_abs(b.lo), max_abs(b.hi));
    args->bounds_o->lower_x = (float)(b.lo.x - pad);
    args->bounds_o->lower_y = (float)(b.lo.y - pad);
    args->bounds_o->lower_z = (float)(b.lo.z - pad);
    args->bounds_o->upper_x = (float)(b.hi.x + pad);
    args->bounds_o->upper_y = (float)(b.hi.y + pad);
    args->bounds_o->upper_z = (float)(b.hi.z + pad);
}

// The world origin and direction of lane i of an N-wide Embree ray block.
inline Vec3 world_origin(RTCRayN* ray, unsigned N, unsigned i) {
    return {RTCRayN_org_x(ray, N, i), RTCRayN_org_y(ray, N, i), RTCRayN_org_z(ray, N, i)};
}
inline Vec3 world_direction(RTCRayN* ray, unsigned N, unsigned i) {
    return {RTCRayN_dir_x(ray, N, i), RTCRayN_dir_y(ray, N, i), RTCRayN_dir_z(ray, N, i)};
}

// A CSG hit's part rides in the hit's u and v (unused by analytic shapes) as exact
// float integers: u = leaf * 2 + flipped, v = the mesh triangle (exact below 2^24).
inline float as_float(uint32_t x) { return (float)x; }

// Calls lane(i, object_from_world) for each active lane i: a static primitive's stored
// inverse, a moving one's made for the lane's ray time (the static case, nearly every
// call, does no per-lane matrix work). The active lanes are gathered into a bit mask
// first and visited by their set bits: of an incoherent packet's 16 lanes only a few
// reach a given primitive, and a branch a lane on which of them do was often mispredicted.
template <class Lane>
inline void for_active_lanes(const AnalyticSet& set, const AnalyticPrim& p, const int* valid, unsigned N, RTCRayN* ray,
                             Lane&& lane) {
    uint32_t active = 0;  // N is at most 16
    for (unsigned i = 0; i < N; ++i) active |= (uint32_t)(valid[i] == -1) << i;
    for (; active; active &= active - 1) {
        unsigned i = (unsigned)__builtin_ctz(active);
        if (p.motion < 0)
            lane(i, p.object_from_world);
        else
            lane(i, set.motions[p.motion].at(RTCRayN_time(ray, N, i)).inverse());
    }
}

// Calls fn(test) with the primitive's shape test on a world ray,
//     test(object_from_world, o, d, tmin, tmax, t, n_world, sub),
// n_world its world normal, not normalised (Scene::surface normalises the normal of the
// hit that wins, and most candidates lose to a nearer one). The kind's test is chosen once
// a callback and inlined into its loop over the lanes, instead of a call and a switch a
// lane; flat shapes (rectangles, discs) solve on the world ray directly.
template <class Fn>
inline void with_shape_test(const AnalyticSet& set, const AnalyticPrim& p, Fn&& fn) {
    // The general way: the ray into the object frame, the normal back out.
    auto in_object = [](auto shape) {
        return [shape](const Affine& inv, const Vec3& ow, const Vec3& dw, double t0, double t1, double& t, Vec3& nw,
                       SubHit& sub) {
            Vec3 n;
            if (!shape(inv.point(ow), inv.vector(dw), t0, t1, t, n, sub)) return false;
            nw = inv.transposed_vector(n);
            return true;
        };
    };
    const double* q = set.params_of(p);
    with_shape(
        p.kind,
        [&](auto s) {
            using S = decltype(s);
            if constexpr (S::flat) {
                fn([](const Affine& inv, const Vec3& o, const Vec3& d, double t0, double t1, double& t, Vec3& nw,
                      SubHit&) { return intersect_flat_world(inv, o, d, t0, t1, t, nw, S::inside); });
            } else {
                fn(in_object([q](const Vec3& o, const Vec3& d, double t0, double t1, double& t, Vec3& n, SubHit&) {
                    return S::intersect(q, o, d, t0, t1, t, n);
                }));
            }
        },
        [&] {
            fn(in_object([&](const Vec3& o, const Vec3& d, double t0, double t1, double& t, Vec3& n, SubHit& sub) {
                return intersect_prim(set, p, o, d, t0, t1, t, n, sub);
            }));
        });
}

// A static sphere's active lanes two at a time (shapes/sphere_pair.h), a lone last one by
// the one-ray test: hit(i, t, n_obj) for each lane that meets it, n_obj its object normal.
template <class Hit>
inline void sphere_lanes(const AnalyticPrim& p, const int* valid, unsigned N, RTCRayN* ray, Hit&& hit) {
    unsigned lane[16], n = 0;
    for (unsigned i = 0; i < N; ++i)
        if (valid[i] == -1) lane[n++] = i;
    const Affine& inv = p.object_from_world;
    unsigned k = 0;
    for (; k + 2 <= n; k += 2) {
        const unsigned i0 = lane[k], i1 = lane[k + 1];
        const Vec3 o[2] = {world_origin(ray, N, i0), world_origin(ray, N, i1)};
        const Vec3 d[2] = {world_direction(ray, N, i0), world_direction(ray, N, i1)};
        const double t0[2] = {RTCRayN_tnear(ray, N, i0), RTCRayN_tnear(ray, N, i1)};
        const double t1[2] = {RTCRayN_tfar(ray, N, i0), RTCRayN_tfar(ray, N, i1)};
        const SpherePair r = intersect_unit_sphere_pair(inv, o, d, t0, t1);
        for (int j = 0; j < 2; ++j)
            if (r.hit[j]) hit(j ? i1 : i0, r.t[j], r.o_obj[j] + r.d_obj[j] * r.t[j]);
    }
    if (k < n) {
        const unsigned i = lane[k];
        double t;
        Vec3 n_obj;
        if (intersect_unit_sphere(inv.point(world_origin(ray, N, i)), inv.vector(world_direction(ray, N, i)),
                                  RTCRayN_tnear(ray, N, i), RTCRayN_tfar(ray, N, i), t, n_obj))
            hit(i, t, n_obj);
    }
}

void intersect_fn(const RTCIntersectFunctionNArguments* args) {
    auto& set = *static_cast<const AnalyticSet*>(args->geometryUserPtr);
    const AnalyticPrim& p = set.prims[args->primID];
    const unsigned N = args->N;
    RTCRayN* ray = RTCRayHitN_RayN(args->rayhit, N);
    RTCHitN* hit = RTCRayHitN_HitN(args->rayhit, N);
    if (p.kind == ShapeKind::Sphere && p.motion < 0) {
        sphere_lanes(p, args->valid, N, ray, [&](unsigned i, double t, const Vec3& n_obj) {
            const Vec3 nw = p.object_from_world.transposed_vector(n_obj);
            RTCRayN_tfar(ray, N, i) = (float)t;
            RTCHitN_Ng_x(hit, N, i) = (float)nw.x;
            RTCHitN_Ng_y(hit, N, i) = (float)nw.y;
            RTCHitN_Ng_z(hit, N, i) = (float)nw.z;
            RTCHitN_u(hit, N, i) = as_float(0);
            RTCHitN_v(hit, N, i) = as_float(0);
            RTCHitN_primID(hit, N, i) = args->primID;
            RTCHitN_geomID(hit, N, i) = args->geomID;
            RTCHitN_instID(hit, N, i, 0) = args->context->instID[0];
        });
        return;
    }
    with_shape_test(set, p, [&](auto test) {
        for_active_lanes(set, p, args->valid, N, ray, [&](unsigned i, const Affine& inv) {
            double t;
            Vec3 nw;
            SubHit sub;
            if (!test(inv, world_origin(ray, N, i), world_direction(ray, N, i), RTCRayN_tnear(ray, N, i),
                      RTCRayN_tfar(ray, N, i), t, nw, sub))
                return;
            RTCRayN_tfar(ray, N, i) = (float)t;
            RTCHitN_Ng_x(hit, N, i) = (float)nw.x;
            RTCHitN_Ng_y(hit, N, i) = (float)nw.y;
            RTCHitN_Ng_z(hit, N, i) = (float)nw.z;
            RTCHitN_u(hit, N, i) = as_float(sub.leaf * 2 + (sub.flipped ? 1 : 0));
            RTCHitN_v(hit, N, i) = as_float(sub.triangle);
            RTCHitN_primID(hit, N, i) = args->primID;
            RTCHitN_geomID(hit, N, i) = args->geomID;
            RTCHitN_instID(hit, N, i, 0) = args->context->instID[0];
        });
    });
}

void occluded_fn(const RTCOccludedFunctionNArguments* args) {
    auto& set = *static_cast<const AnalyticSet*>(args->geometryUserPtr);
    const AnalyticPrim& p = set.prims[args->primID];
    const unsigned N = args->N;
    if (p.kind == ShapeKind::Sphere && p.motion < 0) {
        sphere_lanes(p, args->valid, N, args->ray,
                     [&](unsigned i, double, const Vec3&) { RTCRayN_tfar(args->ray, N, i) = -INFINITY; });
        return;
    }
    with_shape_test(set, p, [&](auto test) {
        for_active_lanes(set, p, args->valid, N, args->ray, [&](unsigned i, const Affine& inv) {
            double t;
            Vec3 nw;
            SubHit sub;
            if (test(inv, world_origin(args->ray, N, i), world_direction(args->ray, N, i),
                     RTCRayN_tnear(args->ray, N, i), RTCRayN_tfar(args->ray, N, i), t, nw, sub))
                RTCRayN_tfar(args->ray, N, i) = -INFINITY;
        });
    });
}

}  // namespace

Vec3 object_centre(const AnalyticSet& set, const AnalyticPrim& prim) {
    Vec3 lo, hi;
    object_box(set, prim, lo, hi);
    return (lo + hi) * 0.5;
}

Bounds3 prim_world_bounds(const AnalyticSet& set, const AnalyticPrim& prim) {
    return world_bounds(set, prim, prim.world_from_object);
}

RTCGeometry make_analytic_geometry(RTCDevice device, const AnalyticSet& set) {
    RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_USER);
    rtcSetGeometryUserPrimitiveCount(g, (unsigned)set.prims.size());
    rtcSetGeometryUserData(g, (void*)&set);
    rtcSetGeometryBoundsFunction(g, bounds_fn, nullptr);
    rtcSetGeometryIntersectFunction(g, intersect_fn);
    rtcSetGeometryOccludedFunction(g, occluded_fn);
    rtcCommitGeometry(g);
    return g;
}

}  // namespace rt
