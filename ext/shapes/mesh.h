// Triangle meshes read from Wavefront OBJ. One Mesh per distinct file; the scene
// instances it as often as the DAG names it.
#pragma once
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "math.h"

namespace rt {

// An error in an OBJ file, with the 1-based line it was found on.
struct ObjError : std::runtime_error {
    std::string path;
    long line;
    ObjError(std::string p, long l, const std::string& what) : std::runtime_error(what), path(std::move(p)), line(l) {}
};

constexpr uint32_t kNoIndex = 0xffffffffu;

struct Mesh {
    std::string path;
    // positions: 3 floats a vertex, plus one float of padding (Embree reads 16 bytes).
    std::vector<float> positions;
    std::vector<uint32_t> triangles;       // 3 position indices a triangle
    std::vector<float> normals;            // 3 floats a `vn`
    std::vector<uint32_t> normal_index;    // 3 a triangle, kNoIndex where the face had none
    std::vector<float> texcoords;          // 2 floats a `vt`
    std::vector<uint32_t> texcoord_index;  // 3 a triangle, kNoIndex where none
    Bounds3 bounds;
    // The faces as the file gave them, kept only when parsed with `polygons` (subdivision
    // needs them): each face's corner count (its triangles are consecutive, fanned from its
    // first corner) and the file line it is on. Empty otherwise.
    std::vector<uint32_t> polygon_sizes;
    std::vector<uint32_t> polygon_lines;
    // Build its BVH with Embree's quick builder (RTC_BUILD_QUALITY_LOW): the large meshes
    // subdivision makes, whose full-quality build would take longer than tracing them.
    bool quick_bvh = false;

    size_t vertex_count() const { return positions.size() / 3; }
    size_t triangle_count() const { return triangles.size() / 3; }
    bool has_normals() const { return !normals.empty(); }
};

// Parses an OBJ file; throws ObjError (file, line, message) on malformed input and
// std::runtime_error when the file cannot be read.
// With `polygons` the faces are also kept as polygons (Mesh::polygon_sizes, polygon_lines).
Mesh load_obj(const std::string& path, bool polygons = false);
// The same parser over text in memory (tests, generated meshes).
Mesh parse_obj(const std::string& text, const std::string& name, bool polygons = false);
// A flat-shaded mesh from arrays (the older gr.mesh(name, vertices, faces) form):
// `positions` 3 doubles a vertex, `triangles` 3 0-based indices a triangle. Throws
// std::invalid_argument for an index out of range or a coordinate outside float range
// (the Lua side reports these first, with the scene line).
Mesh mesh_from_arrays(const double* positions, size_t vertex_count, const int64_t* triangles, size_t triangle_count,
                      const std::string& name);
// Gives every face without `vn` interpolated vertex normals: at each vertex the unit face
// normals of the faces around it, each weighted by the face's angle at that vertex (so a
// vertex's normal does not depend on how its faces were cut into triangles).
void generate_smooth_normals(Mesh& mesh);
// Renumbers the `vn` in the order the triangles first use them (unused ones after, in their
// order), so the normals a hit reads sit next to its neighbours' rather than wherever the
// file put them: one cache miss shared by several hits instead of three a hit on a large
// mesh whose vertices are numbered out of surface order. Only indices change; every
// triangle keeps the same three normal values.
void order_normals_by_use(Mesh& mesh);

}  // namespace rt
