// All analytic primitives of a scene (spheres, boxes, cylinders, ..., CSG solids) as ONE
// Embree user geometry in the top-level scene: Embree's BVH holds them beside the mesh
// instances, and the callbacks below solve each shape exactly in its object frame, in
// double precision. One file per shape in this directory holds its maths.
#pragma once
#include <embree3/rtcore.h>

#include <cstdint>
#include <memory>
#include <vector>

#include "math.h"
#include "motion/motion.h"
#include "shapes/registry.h"

namespace rt {

// Doubles of per-primitive parameters an analytic kind needs (its trait's params).
int shape_param_count(ShapeKind kind);
// All the doubles a primitive of `kind` carries, its fixed params then any tail (a blob's
// balls), read from q, its params (which hold at least the fixed ones).
int shape_params_length(ShapeKind kind, const double* q);
// Whether an analytic kind bounds a solid CSG can use (its trait's solid).
bool shape_is_solid(ShapeKind kind);

struct AnalyticPrim {
    ShapeKind kind;
    int32_t material;
    Affine world_from_object;
    Affine object_from_world;
    uint32_t data = 0;    // offset of its parameters in AnalyticSet::params, or its CSG tree
    int32_t motion = -1;  // its Motion in AnalyticSet::motions, or -1: static (the two above hold)
};

struct CsgTree;

// What the user geometry's callbacks read: the primitives and what they point into.
struct AnalyticSet {
    AnalyticSet();
    ~AnalyticSet();
    std::vector<AnalyticPrim> prims;
    std::vector<double> params;
    std::vector<std::unique_ptr<CsgTree>> csg;
    std::vector<Motion> motions;  // of the moving primitives only
    const double* params_of(const AnalyticPrim& p) const { return params.empty() ? nullptr : &params[p.data]; }
};

// Which part of a CSG solid a hit is on (zero for other shapes): the leaf, whether its
// normal was flipped (a subtracted surface), and the triangle for a mesh leaf.
struct SubHit {
    uint32_t leaf = 0;
    bool flipped = false;
    uint32_t triangle = 0;
};

// Object-space nearest hit of one primitive in (tmin, tmax); n_obj is the unnormalised
// outward object normal (for CSG, in the solid's frame, already flipped where subtracted).
bool intersect_prim(const AnalyticSet& set, const AnalyticPrim& prim, const Vec3& o_obj, const Vec3& d_obj, double tmin,
                    double tmax, double& t, Vec3& n_obj, SubHit& sub);
// Texture coordinates and object-space derivatives dp/du, dp/dv at an object-space point
// on the shape; n_obj is the outward object normal there (it tells a box which face).
void surface_params(ShapeKind kind, const double* params, const Vec3& p_obj, const Vec3& n_obj, double& u, double& v,
                    Vec3& dpdu, Vec3& dpdv);
// Object-space bounds of a simple kind (the plane's: kPlaneExtent square, see plane.h).
void shape_object_bounds(ShapeKind kind, const double* params, Vec3& lo, Vec3& hi);

// The centre of a primitive's object-space bounds: what a moving one turns about.
Vec3 object_centre(const AnalyticSet& set, const AnalyticPrim& prim);
// A primitive's world bounds at shutter open (a density grid's box, media/grid.h).
Bounds3 prim_world_bounds(const AnalyticSet& set, const AnalyticPrim& prim);

// A primitive's transforms at shutter fraction `time` (a static one's are fixed).
struct PrimFrame {
    Affine world_from_object, object_from_world;
};
inline PrimFrame frame_at(const AnalyticSet& set, const AnalyticPrim& prim, float time) {
    if (prim.motion < 0) return {prim.world_from_object, prim.object_from_world};
    Affine w = set.motions[prim.motion].at(time);
    return {w, w.inverse()};
}

// Creates the user geometry over `set` (which must outlive it) on `device`.
RTCGeometry make_analytic_geometry(RTCDevice device, const AnalyticSet& set);

}  // namespace rt
