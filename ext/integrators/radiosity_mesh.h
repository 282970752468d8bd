// The patch mesh of the radiosity integrator (integrators/radiosity.h). Every diffuse
// surface the solver can carry is a set of faces, each a map of the unit square (s, t) onto
// the surface: a rectangle or a box face (a flat parallelogram), a disc (polar), a sphere
// (latitude, longitude), the side of a cylinder or cone (a lathe: s up the axis, t around
// it; their caps are discs), a torus (s around the tube, t around the axis) or a mesh
// triangle (s from its first corner, t along the opposite edge). A flat surface
// (rectangle, disc, triangle) has two faces, one a side; a box's faces, a sphere, a torus
// and a cylinder's or cone's faces face outwards only. A mesh finer than the patch size is
// cut into clusters instead (radiosity_triangles.cpp): a cluster is one patch of nearby
// triangles facing one way (two faces, one a side), s running over its triangles by area.
// CSG solids, blobs, implicit surfaces and quadrics are found along lines and their
// crossings cut into clusters too (radiosity_surfels.cpp), a front face each; a plane is a
// flat face under the rest of the scene. A moving solid is meshed where it is at shutter
// open.
//
// A face is cut into a grid of patches about patch_size across (the shooters), and each
// patch into a quadtree of elements (the leaves), split where the radiosity changes fast.
// The receivers are the elements' corners (vertices, shared between neighbours of a face):
// each holds the irradiance arriving there, and the camera sees an element's irradiance
// interpolated bilinearly between its corners (smooth radiosity), times the surface's kd / pi.
// Element corners sit on an integer grid of kFine steps a patch, so a vertex is found again
// by its (face, i, j) whichever element names it.
#pragma once
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "integrators/radiosity_formfactor.h"
#include "math.h"
#include "scene.h"

namespace rt {

enum class RadFaceKind : uint8_t { Flat, Disc, Sphere, Triangle, Lathe, Torus, Cluster };

constexpr int kRadLevels = 6;                 // an element is at most 2^6 times finer than its patch
constexpr uint32_t kFine = 1u << kRadLevels;  // integer steps a patch, along each side

struct RadFace {
    RadFaceKind kind = RadFaceKind::Flat;
    bool back = false;   // the back side of a flat surface: its normal reversed, it emits nothing
    bool moves = false;  // its solid moves while the shutter is open: meshed where it is at open
    int32_t solid = -1, material = -1;
    Affine m, inv;                // Flat: the square [-1,1]^2 at y = 0; Disc: the unit disc; Sphere: the unit sphere;
                                  // Lathe: radius r0 + (r1 - r0) s about the y axis at y = 2 s - 1;
                                  // Torus: the core circle of radius 1 about the y axis, s around the tube (radius r0)
    double r0 = 1, r1 = 1;        // Lathe: its radius at y = -1 and at y = 1 (a cone's apex: 0)
    Vec3 c[3];                    // Triangle: its world corners in the mesh's order
    Vec3 n;                       // Flat, Disc, Triangle: the world normal of this side
    uint32_t tri0 = 0, tris = 0;  // Cluster: its triangles, RadiosityMesh::cluster_tris[tri0 ...]
    double area = 0;              // Cluster: the sum of its triangles' areas
    double lift = 0;              // Cluster: how far its points are lifted off its triangles along their
                                  // normals, to be outside the surface they stand for (a Bezier patch's)
    Vec3 kd, emission;
    uint32_t nu = 1, nv = 1;  // its patches along s and t
    uint32_t first = 0;       // its nu * nv patches' root nodes are nodes[first ...]
    bool wraps() const {
        return kind == RadFaceKind::Disc || kind == RadFaceKind::Sphere || kind == RadFaceKind::Lathe ||
               kind == RadFaceKind::Torus;
    }
    bool wraps_s() const { return kind == RadFaceKind::Torus; }  // s wraps too: around the tube
    // Whether the parameterisation collapses the edge s = 0 (or s = 1) to one point: a
    // disc's centre, a sphere's poles, a triangle's first corner, a cone's apex.
    bool collapses_at_0() const {
        return kind == RadFaceKind::Disc || kind == RadFaceKind::Sphere || kind == RadFaceKind::Triangle ||
               (kind == RadFaceKind::Lathe && r0 == 0);
    }
    bool collapses_at_1() const { return kind == RadFaceKind::Sphere || (kind == RadFaceKind::Lathe && r1 == 0); }
    uint32_t width() const { return nu * kFine; }
    uint32_t height() const { return nv * kFine; }
};

// An element (a leaf) or an element split into four (child: the first of its children).
struct RadNode {
    uint32_t face = 0;
    uint32_t i0 = 0, j0 = 0, size = kFine;  // its corner and side on the face's fine grid
    int32_t child = -1;
    uint32_t patch = 0;  // its patch's root node
    uint32_t v[4] = {};  // corner vertices: (i0, j0), (i0 + size, j0), (i0, j0 + size), (i0 + size, j0 + size)
    double area = 0;     // world area
    Vec3 unshot;         // a leaf's radiance received and not yet shot on (solver only)
};

// A Bezier primitive's own parameters (shapes/bezier.h) and transform, for finding a hit's
// patch and (u, v) again.
struct BezierSolid {
    std::vector<double> params;
    Affine m, inv;
};

// A sampled solid's crossings (radiosity_surfels.cpp) by cell of a grid, for finding the
// cluster of a hit: keys sorted, ids[k] the crossing in cell keys[k]; p, n by crossing.
struct SampledSolid {
    Vec3 lo;
    double cell = 0;
    std::vector<uint64_t> keys;
    std::vector<uint32_t> ids;
    std::vector<Vec3> p, n;
};

// A triangle of a cluster: world corners, the unit normal of the cluster's front side, and
// the share of the cluster's area up to and including it.
struct RadClusterTri {
    Vec3 c[3], n;
    double cdf = 0;
};

// The points a split adds, in halves of the node's side: edge midpoints and centre.
constexpr int kSplitPoints[5][2] = {{1, 0}, {0, 1}, {2, 1}, {1, 2}, {1, 1}};

// How a solid's faces were made, which says how a hit on it finds its face (locate).
enum class RadSolid : uint8_t {
    Mapped,          // a primitive's map of the unit square (or no faces)
    Mesh,            // a mesh, a face pair a triangle
    MeshClusters,    // a mesh in clusters (radiosity_triangles.cpp)
    BezierClusters,  // Bezier patches, tessellated, in clusters
    Sampled,         // found along lines, in clusters (radiosity_surfels.cpp)
    Plane,           // a plane's face under the rest of the scene
};

// Which part of a vertex's irradiance a lookup takes: all of it, all but the point
// lights' direct light (Ep), or the indirect light only (E - Ed).
enum class RadPart : uint8_t { All, WithoutPoints, Indirect };

struct RadVertex {
    Vec3 p, n;  // world point and the normal of its face's side
    Vec3 E;     // irradiance arriving (the solution)
    Vec3 Ed;    // ... of it, straight from the lights (a gather ray meeting a cluster traces that part itself)
    Vec3 Ep;    // ... of that, from point lights (the camera traces their light again: radiosity.cpp)
    uint32_t face = 0, i = 0, j = 0;
};

struct RadiosityMesh {
    std::vector<RadFace> faces;
    std::vector<RadNode> nodes;
    std::vector<RadVertex> vertices;
    std::unordered_map<uint64_t, uint32_t> vertex_of;  // (face, i, j) key -> vertex
    // Scene::surface's solid -> its faces [first, first + count); a mesh instance's faces are
    // two a triangle (front, back) in triangle order.
    std::vector<uint32_t> solid_first, solid_count;
    std::vector<RadSolid> solid_mesh;  // by solid: how its faces were made
    std::vector<RadClusterTri> cluster_tris;
    std::vector<std::vector<uint32_t>> cluster_of;  // by solid: a clustered mesh's triangle -> its front face
    std::vector<BezierSolid> bezier_of;             // by solid: a Bezier primitive's
    std::vector<SampledSolid> sampled_of;           // by solid: a sampled solid's crossings
    // What it cannot carry, counted for the warning: unmeshed primitives by kind name.
    std::vector<std::pair<std::string, size_t>> skipped;

    // The faces of `scene`'s diffuse surfaces, each cut into patches about patch_size across,
    // at most max_roots patches in all (emitters aside: they are always meshed): the
    // primitives first, then the mesh instances with the fewest triangles first; a surface
    // whose patches would pass the budget is left out (skipped as "surface beyond
    // max_patches": gathered where seen, radiosity.h), and so is a mesh much finer than the
    // patch size ("mesh finer than patch_size"), so that a scene of many triangles solves
    // in bounded time.
    void build(const Scene& scene, double patch_size, size_t max_roots = SIZE_MAX);
    // Mesh instance k's faces (radiosity_triangles.cpp): two a triangle, or two a cluster
    // of about patch_size^2 of area when the mesh is finer than that; false if it has none.
    bool add_mesh(const Scene& scene, size_t k, double patch_size);
    // Bezier primitive `prim`'s patches, each tessellated into triangles, in clusters
    // (radiosity_triangles.cpp); and the front or back face of a hit on one (world point p,
    // geometric normal n), found on its patch again as the shape finds a hit's (u, v).
    void add_bezier(const Scene& scene, size_t prim, double patch_size);
    bool locate_bezier(int32_t solid, const Vec3& p, const Vec3& n, bool front, uint32_t& f) const;
    // Analytic primitive `prim`'s surface found along isotropic lines, its crossings in
    // clusters (radiosity_surfels.cpp): a CSG solid's, a blob's, an implicit surface's; false
    // if it is unbounded (a half-space: not carried). And the front face of a hit
    // on it at world point p whose outward normal is `outward`: the nearest crossing's.
    bool add_sampled(const Scene& scene, size_t prim, double patch_size);
    bool locate_sampled(int32_t solid, const Vec3& p, const Vec3& outward, uint32_t& f) const;
    // Plane `prim`'s upper side under `around` (the rest of the scene's extent, grown by a
    // quarter of its diagonal each way) as one flat face (RadSolid::Plane); false if `around`
    // is empty. A hit on the plane outside it is not located (it is gathered).
    bool add_plane(const Scene& scene, size_t prim, const Bounds3& around, double patch_size);
    // The box holding every face's points (a cluster's: its pieces' corners).
    Bounds3 extent() const;
    // Face f with its material's colours and its patches about patch_size across.
    void add_face(const Scene& scene, RadFace f, double lu, double lv, double patch_size);
    // The triangle of cluster f at area share s, and where s falls in it (r in [0, 1]).
    const RadClusterTri& cluster_at(const RadFace& f, double s, double& r) const;
    // Whether solid's faces are clusters (a fine mesh's, Bezier patches', a sampled solid's).
    bool clustered(int32_t solid) const {
        if (solid < 0 || (size_t)solid >= solid_mesh.size()) return false;
        const RadSolid k = solid_mesh[solid];
        return k == RadSolid::MeshClusters || k == RadSolid::BezierClusters || k == RadSolid::Sampled;
    }
    // Whether node nd may split: not finer than the fine grid, not a cluster (one value).
    bool splits(const RadNode& nd) const { return nd.size > 1 && faces[nd.face].kind != RadFaceKind::Cluster; }
    // World point, unit normal of the face's side, and area element |dp/ds x dp/dt| at (s, t).
    Vec3 point(const RadFace& f, double s, double t) const;
    Vec3 normal(const RadFace& f, double s, double t) const;
    double jacobian(const RadFace& f, double s, double t) const;
    // Where the vertex at fine-grid (i, j) of face f receives: its point and normal.
    void place(uint32_t f, uint32_t i, uint32_t j, Vec3& p, Vec3& n) const;
    // The vertex at fine-grid (i, j) of face f, made (with E zero) if it is new; `made` says so.
    uint32_t vertex(uint32_t f, uint32_t i, uint32_t j, bool* made = nullptr);
    // Node n's four children, their corners (new vertices: with E zero) and areas.
    void split(uint32_t n);
    // The same, the new corners taking E from got[k], the values at kSplitPoints[k] (and
    // Ed from direct[k], Ep from points[k]).
    void split_with(uint32_t n, const Vec3* got, const Vec3* direct, const Vec3* points);
    // Where the split point k of node nd is on the fine grid, and in (s, t).
    void split_point(const RadNode& nd, int k, uint32_t& i, uint32_t& j) const;
    void set_area(RadNode& nd) const;
    // The contour of face f's [s0, s1] x [t0, t1] (its corners wound to the face's side).
    RadPatch patch(const RadFace& f, double s0, double s1, double t0, double t1, double area) const;
    // The leaf of face f holding (s, t) and where in it: (a, b) in [0, 1]^2. A hint (the
    // leaf found last, or anything) is tried before the descent from the patch and set to
    // the leaf found: the camera's samples of a pixel mostly meet one leaf. The leaf is
    // the same with or without it.
    uint32_t leaf(uint32_t f, double s, double t, double& a, double& b, uint32_t* hint = nullptr) const;
    // Irradiance at (s, t) of face f, bilinear between the leaf's corners (a cluster's: their
    // mean): the part of it a camera that traces the rest itself takes.
    Vec3 irradiance(uint32_t f, double s, double t, uint32_t* hint = nullptr, RadPart part = RadPart::All) const;
    // The face and (s, t) of a hit on `solid`: world point p and geometric normal n,
    // `front` side, Embree's barycentrics and triangle for a mesh; false if the solid has
    // no faces.
    bool locate(int32_t solid, const Vec3& p, const Vec3& n, bool front, unsigned prim, float u, float v, uint32_t& f,
                double& s, double& t) const;
    std::vector<uint32_t> leaves() const;               // every leaf, in node order
    std::vector<uint32_t> leaves_of(uint32_t n) const;  // the leaves under node n
};

}  // namespace rt
