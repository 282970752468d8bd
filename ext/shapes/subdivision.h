// Subdivision surfaces (gr.mesh's `subdivide` option): Catmull-Clark over any polygon mesh
// and Loop over triangle meshes, refined `level` times, then every vertex moved to its exact
// limit position and given its exact limit normal (the limit masks of the scheme). The result
// is an ordinary triangle Mesh (its triangles' corners lie on the limit surface, shaded with
// the limit normals), so instancing, CSG, area lights, motion and textures take it as any mesh.
//
// Boundaries follow the boundary curve rules: a boundary edge's new point is its midpoint and
// a boundary vertex moves to (a + 6v + b) / 8 of itself and its two boundary neighbours, so a
// boundary converges to the uniform cubic B-spline of the boundary polygon (limit
// (a + 4v + b) / 6). A corner, a vertex with a single face, stays where it is (the B-spline
// ends there as if the polygon ran on, mirrored through it): OpenSubdiv's
// VTX_BOUNDARY_EDGE_AND_CORNER, Embree's RTC_SUBDIVISION_MODE_PIN_CORNERS. (Smoothed like the
// other boundary vertices instead, a Catmull-Clark corner has no tangent plane: the two
// directions across it shrink alike, a quarter a level, and the surface's normal there
// depends on the direction it is approached from.)
//
// Vertex numbering: each refinement keeps the vertices it had (vertex i of the file is vertex
// i of the result, at its limit position), then adds one vertex an edge (edges numbered in
// the order the faces' corners first use them, faces in file order) and, for Catmull-Clark,
// one a face, in face order.
#pragma once
#include <cstdint>
#include <vector>

#include "shapes/mesh.h"

namespace rt {

enum class SubdivisionScheme : int32_t { CatmullClark, Loop };

struct SubdivisionSchemeInfo {
    const char* name;  // as gr.mesh's `subdivide` option spells it
    SubdivisionScheme scheme;
    const char* doc;
};

// The schemes, in the order messages list them.
const std::vector<SubdivisionSchemeInfo>& subdivision_schemes();
constexpr int kMinSubdivisionLevel = 1;
constexpr int kMaxSubdivisionLevel = 8;

// Triangles the result of subdividing `control` (parsed with polygons) `level` times has.
uint64_t subdivided_triangle_count(const Mesh& control, SubdivisionScheme scheme, int level);

// The limit-surface triangle mesh of `control`, which must have been parsed with polygons
// (Mesh::polygon_sizes). Throws ObjError (the file, the face's line) when the mesh cannot be
// subdivided: an edge in more than two faces, faces around an edge not oriented alike, a
// face repeating a vertex, faces meeting only at a vertex, or (Loop) a face that is not a
// triangle. Texture coordinates (`vt`) are refined linearly within each face; the file's
// `vn` are replaced by the limit normals.
Mesh subdivide(const Mesh& control, SubdivisionScheme scheme, int level);

}  // namespace rt
