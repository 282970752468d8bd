// Constructive solid geometry: union, intersection and difference of solids (analytic
// shapes, closed meshes, other CSG nodes), as one primitive of the top-level BVH whose
// leaves are solved inside it.
//
// A ray is classified by span arithmetic done as one sweep: every crossing of every leaf
// along the whole line is listed with whether it enters or leaves that leaf, the list is
// sorted, and walking it keeps each leaf's inside/outside state; the tree's boolean
// expression, re-evaluated after each crossing, says where the ray enters or leaves the
// result. Such a transition is a surface of the result, owned by the leaf that crossed
// there; its outward normal is the leaf's, flipped when the leaf was left while the result
// was entered (or the reverse): the subtracted surfaces of a difference.
//
// Coincident faces: crossings closer than kCsgCoincident (relative to the distance) count
// as one event. All of them are applied before the expression is evaluated again, so a
// face shared by A and B of A - B, or two touching faces inside a union, makes no surface;
// when a group does change the result, the surface is that of the lowest-numbered leaf in
// the group (leaves are numbered depth first, first operand first).
#pragma once
#include <embree3/rtcore.h>

#include <memory>
#include <vector>

#include "shapes/analytic.h"
#include "shapes/mesh_shape.h"

namespace rt {

constexpr double kCsgCoincident = 1e-9;

// A node's operation (_core.CsgOp): a leaf, or the boolean of its two operands.
enum class CsgOp : int32_t { Leaf = -1, Union = 0, Intersection = 1, Difference = 2 };

struct CsgLeaf {
    ShapeKind kind = ShapeKind::Sphere;  // ignored for a mesh leaf
    std::shared_ptr<MeshShape> mesh;     // set for a mesh leaf
    RTCScene mesh_bvh = nullptr;
    int32_t material = 0;
    std::vector<double> params;
    Affine csg_from_leaf, leaf_from_csg;
    Bounds3 bounds;    // in the solid's frame (set by csg_prepare)
    bool cull = true;  // a line missing `bounds` has no crossing (not so for a half-space)
};

// A node of the expression: op < 0 is a leaf (a = its index in leaves), else a and b are
// node indices of the two operands.
struct CsgNodeRec {
    int32_t op;
    int32_t a, b;
};

struct CsgTree {
    std::vector<CsgLeaf> leaves;
    std::vector<CsgNodeRec> nodes;
    int32_t root = 0;
    Bounds3 bounds;  // in the CSG solid's own frame
};

// Checks the tree (indices, solid leaves, no cycles), builds the mesh BVHs and the bounds.
// Throws std::invalid_argument.
void csg_prepare(CsgTree& tree);
// Nearest surface of the result along o + t d (the solid's frame) in (tmin, tmax).
bool csg_intersect(const CsgTree& tree, const Vec3& o, const Vec3& d, double tmin, double tmax, double& t, Vec3& n_obj,
                   SubHit& sub);

}  // namespace rt
