// All analytic primitives of a scene (spheres, boxes, ...) as ONE Embree user geometry in
// the top-level scene: Embree's BVH holds them beside the mesh instances, and the callbacks
// below solve each shape exactly in its object frame, in double precision.
#pragma once
#include <embree3/rtcore.h>

#include <cstdint>
#include <vector>

#include "math.h"

namespace rt {

enum class ShapeKind : int32_t { Sphere = 0, Box = 1 };

struct AnalyticPrim {
    ShapeKind kind;
    int32_t material;
    Affine world_from_object;
    Affine object_from_world;
};

// Object-space intersection of one primitive; n_obj is the unnormalised object normal.
bool intersect_prim(const AnalyticPrim& prim, const Vec3& o_obj, const Vec3& d_obj, double tmin, double tmax,
                    double& t, Vec3& n_obj);
// Texture coordinates and object-space derivatives dp/du, dp/dv at an object-space point
// on the shape; n_obj is the outward object normal there (it tells a box which face).
void surface_params(ShapeKind kind, const Vec3& p_obj, const Vec3& n_obj, double& u, double& v, Vec3& dpdu,
                    Vec3& dpdv);
// World-space unit normal from an object-space normal (inverse transpose).
inline Vec3 world_normal(const AnalyticPrim& prim, const Vec3& n_obj) {
    return normalize(prim.object_from_world.transposed_vector(n_obj));
}

// Creates the user geometry over `prims` (which must outlive it) on `device`.
RTCGeometry make_analytic_geometry(RTCDevice device, const std::vector<AnalyticPrim>& prims);

}  // namespace rt
