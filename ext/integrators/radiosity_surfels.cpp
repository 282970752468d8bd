// The solids the radiosity mesh has no map of the unit square for (radiosity_mesh.h): CSG
// solids, blobs, implicit surfaces, quadrics. Their surface is found by the primitive's own
// intersector along lines spread evenly over every place and direction (isotropic lines
// through the solid's bounding sphere): by Crofton's formula such lines cross a piece of
// surface in proportion to its area, whatever its shape or normal, so each crossing stands
// for the same share of the area (twice a line's cell of the grid over the directions;
// their count times it is the solid's area). The crossings, each a point with its normal
// and material, are cut into clusters as a fine mesh's triangles are (radiosity_clusters.h):
// the solid receives and passes its light on at the cost of its area. A closed solid's
// clusters have a front only. A hit on the solid finds its cluster by the nearest crossing
// on the same side. A plane (a half-space) is one flat face under the rest of the scene.
#include <algorithm>
#include <cmath>

#include "csg/csg.h"
#include "integrators/radiosity_clusters.h"
#include "shapes/plane.h"

namespace rt {

namespace {

constexpr double kLinesPerPatchArea = 64;  // lines a patch_size^2 of the bounding disc: ~32 crossings a cluster
constexpr size_t kMinLines = 256, kMaxLines = size_t(1) << 18;
constexpr double kCrossingsPerCluster = 32;
constexpr size_t kDirections = 128;    // the most: the projected area is smooth in the direction
constexpr int kMaxLineCrossings = 64;  // along one line

// Whether every one of kEnclosure rays over the hemisphere of n at world point x (cosine
// spread, turned by `salt`) meets the primitive again within its bounding sphere's reach.
constexpr int kEnclosure = 8;
bool enclosed(const AnalyticSet& set, const AnalyticPrim& p, const Vec3& x, const Vec3& n, double R, uint32_t salt) {
    Vec3 a, b;
    orthonormal_basis(n, a, b);
    const Vec3 o = p.object_from_world.point(x + n * (1e-6 * R));
    const double turn = std::fmod(0.5 + (double)salt * 0.6180339887498949, 1.0);
    for (int k = 0; k < kEnclosure; ++k) {
        const double u = (k + 0.5) / kEnclosure, phi = 2 * M_PI * (turn + k * 0.375);  // spread around
        const double r = std::sqrt(u), h = std::sqrt(std::max(0.0, 1 - u));
        const Vec3 d = a * (r * std::cos(phi)) + b * (r * std::sin(phi)) + n * h;
        double t;
        Vec3 no;
        SubHit sub;
        if (!intersect_prim(set, p, o, p.object_from_world.vector(d), 0, 4 * R, t, no, sub)) return false;
    }
    return true;
}

uint64_t cell_key(int64_t x, int64_t y, int64_t z) {
    return (uint64_t)(x & 0x1fffff) | ((uint64_t)(y & 0x1fffff) << 21) | ((uint64_t)(z & 0x1fffff) << 42);
}

}  // namespace

bool RadiosityMesh::add_sampled(const Scene& scene, size_t prim, double patch) {
    const AnalyticSet& set = scene.analytic();
    const AnalyticPrim& p = set.prims[prim];
    const Bounds3 b = prim_world_bounds(set, p);
    const Vec3 centre = (b.lo + b.hi) * 0.5;
    const double R = 0.5 * length(b.hi - b.lo) * 1.001;
    // A half-space (a plane, a union with one) reaches kPlaneExtent: no area to sample.
    if (!(R > 0) || !(R < 0.1 * kPlaneExtent)) return false;
    const double want = kLinesPerPatchArea * M_PI * R * R / (patch * patch);
    const size_t lines = std::isfinite(want) ? std::clamp((size_t)want, kMinLines, kMaxLines) : kMinLines;
    // Stratified: directions spread over the sphere (a Fibonacci spiral), and along each a
    // n x n grid of lines over the square around the bounding sphere, shifted by a cell's
    // share from the 2-D golden sequence. Along one direction the crossings times a cell's
    // area are the surface's projected area (|n.w| dA, summed); over the directions its
    // mean is half the area.
    const size_t dirs = std::min(kDirections, lines / 16);
    const size_t n = (size_t)std::ceil(std::sqrt((double)lines / (double)dirs));
    const double cell = 2 * R / (double)n;
    const double share = 2 * cell * cell / (double)dirs;  // the area a crossing stands for
    const CsgTree* tree = p.kind == ShapeKind::Csg ? set.csg[p.data].get() : nullptr;
    bool emits = false;  // an emitter shoots from patches with a contour: such a solid is left out
    auto carried = [&](int32_t m) {
        if (m < 0 || (size_t)m >= scene.materials.size()) return false;
        const Material& mat = scene.materials[m];
        emits = emits || mat.emissive();
        return max_component(mat.kd) > 0;
    };
    std::vector<ClusterPiece> pieces;
    constexpr double kGolden = 1.6180339887498949, kPlastic = 1.3247179572447460;
    for (size_t k = 0; k < dirs * n * n; ++k) {
        const size_t d = k / (n * n), i = k % n, j = (k / n) % n;
        const double z = 1 - (2 * (double)d + 1) / (double)dirs, sz = std::sqrt(std::max(0.0, 1 - z * z));
        const double phi = 2 * M_PI * std::fmod((double)d / kGolden, 1.0);
        const Vec3 w(sz * std::cos(phi), sz * std::sin(phi), z);
        Vec3 a, c;
        orthonormal_basis(w, a, c);
        const double sa = std::fmod(0.5 + (double)(d + 1) / kPlastic, 1.0);
        const double sc = std::fmod(0.5 + (double)(d + 1) / (kPlastic * kPlastic), 1.0);
        const double x = -R + ((double)i + sa) * cell, y = -R + ((double)j + sc) * cell;
        const Vec3 o = centre + a * x + c * y - w * (2 * R);
        const Vec3 oo = p.object_from_world.point(o), wo = p.object_from_world.vector(w);
        double tmin = 0;
        for (int crossing = 0; crossing < kMaxLineCrossings; ++crossing) {
            double t;
            Vec3 no;
            SubHit sub;
            if (!intersect_prim(set, p, oo, wo, tmin, 4 * R, t, no, sub)) break;
            tmin = t + 1e-7 * R;
            const int32_t material = tree ? tree->leaves[sub.leaf].material : p.material;
            const Vec3 nw = p.object_from_world.transposed_vector(no);
            const double len = length(nw);
            if (!carried(material) || !(len > 0)) continue;
            ClusterPiece q;
            q.c[0] = q.c[1] = q.c[2] = q.centre = o + w * t;
            q.n = nw / len, q.area = share, q.material = material;
            q.id = (uint32_t)pieces.size();
            pieces.push_back(q);
        }
    }
    if (emits) return false;
    if (pieces.empty()) return true;  // nothing diffuse (glass), or too small for any line to meet
    double area = share * (double)pieces.size();
    // A solid much smaller than a patch met by kMinLines lines has more crossings than its
    // one cluster needs: every k-th is kept (from every direction alike), each standing for
    // more of the area, which stays what all the lines found.
    const double keep = std::max(kCrossingsPerCluster, kCrossingsPerCluster * area / (patch * patch));
    if ((double)pieces.size() > 2 * keep) {
        const size_t k = (size_t)std::ceil((double)pieces.size() / keep);
        size_t kept = 0;
        for (size_t i = 0; i < pieces.size(); i += k)
            pieces[kept] = pieces[i], pieces[kept].id = (uint32_t)kept, ++kept;
        pieces.resize(kept);
        for (ClusterPiece& q : pieces) q.area = area / (double)kept;
    }
    // A crossing the solid itself closes in on every side (a sealed cavity's wall) trades
    // light with nothing outside: in a cluster it would dim the cluster's one value and
    // shoot into the walls around it. Such crossings are dropped, and the area they stood
    // for with them.
    size_t open = 0;
    for (const ClusterPiece& q : pieces)
        if (!enclosed(set, p, q.centre, q.n, R, q.id)) pieces[open] = q, pieces[open].id = (uint32_t)open, ++open;
    pieces.resize(open);
    if (pieces.empty()) return true;
    area = pieces[0].area * (double)open;
    SampledSolid& g = sampled_of[prim];
    if (std::isfinite(patch)) {  // the crossings by cell, for locate_sampled
        g.cell = 1.5 * std::sqrt(area / (double)pieces.size());
        g.lo = b.lo;
        std::vector<std::pair<uint64_t, uint32_t>> by(pieces.size());
        g.p.resize(pieces.size()), g.n.resize(pieces.size());
        for (const ClusterPiece& q : pieces) {
            const Vec3 x = (q.centre - g.lo) / g.cell;
            by[q.id] = {cell_key((int64_t)std::floor(x.x), (int64_t)std::floor(x.y), (int64_t)std::floor(x.z)), q.id};
            g.p[q.id] = q.centre, g.n[q.id] = q.n;
        }
        std::sort(by.begin(), by.end());
        g.keys.resize(by.size()), g.ids.resize(by.size());
        for (size_t k = 0; k < by.size(); ++k) g.keys[k] = by[k].first, g.ids[k] = by[k].second;
    }
    add_clusters(*this, scene, prim, pieces, area, patch, false);
    solid_mesh[prim] = RadSolid::Sampled;
    return true;
}

bool RadiosityMesh::locate_sampled(int32_t solid, const Vec3& p, const Vec3& outward, uint32_t& f) const {
    const SampledSolid& g = sampled_of[solid];
    if (!(g.cell > 0)) return false;
    const Vec3 x = (p - g.lo) / g.cell;
    const int64_t cx = (int64_t)std::floor(x.x), cy = (int64_t)std::floor(x.y), cz = (int64_t)std::floor(x.z);
    double best = INFINITY;
    uint32_t found = UINT32_MAX;
    for (int64_t dz = -1; dz <= 1; ++dz)
        for (int64_t dy = -1; dy <= 1; ++dy)
            for (int64_t dx = -1; dx <= 1; ++dx) {
                const uint64_t key = cell_key(cx + dx, cy + dy, cz + dz);
                auto it = std::lower_bound(g.keys.begin(), g.keys.end(), key);
                for (; it != g.keys.end() && *it == key; ++it) {
                    const uint32_t id = g.ids[(size_t)(it - g.keys.begin())];
                    if (dot(g.n[id], outward) <= 0) continue;  // the other side of a thin wall
                    const double d = length(g.p[id] - p);
                    if (d < best || (d == best && id < found)) best = d, found = id;
                }
            }
    if (found == UINT32_MAX || cluster_of[solid][found] == UINT32_MAX) return false;
    f = cluster_of[solid][found];
    return true;
}

bool RadiosityMesh::add_plane(const Scene& scene, size_t prim, const Bounds3& around, double patch) {
    if (!(around.lo.x <= around.hi.x)) return false;
    const AnalyticPrim& p = scene.analytic().prims[prim];
    const Vec3 grow = Vec3(1, 1, 1) * (0.25 * length(around.hi - around.lo));
    const Vec3 lo = around.lo - grow, hi = around.hi + grow;
    double x0 = INFINITY, x1 = -INFINITY, z0 = INFINITY, z1 = -INFINITY;
    for (int k = 0; k < 8; ++k) {  // the box's shadow on the plane, in the plane's own (x, z)
        const Vec3 q = p.object_from_world.point({k & 1 ? hi.x : lo.x, k & 2 ? hi.y : lo.y, k & 4 ? hi.z : lo.z});
        x0 = std::min(x0, q.x), x1 = std::max(x1, q.x), z0 = std::min(z0, q.z), z1 = std::max(z1, q.z);
    }
    x0 = std::max(x0, -kPlaneExtent), x1 = std::min(x1, kPlaneExtent);
    z0 = std::max(z0, -kPlaneExtent), z1 = std::min(z1, kPlaneExtent);
    if (!(x0 < x1 && z0 < z1)) return false;
    Affine local;  // the unit square [-1, 1]^2 at y = 0 onto [x0, x1] x [z0, z1]
    local.m[0][0] = 0.5 * (x1 - x0), local.m[0][3] = 0.5 * (x0 + x1);
    local.m[2][2] = 0.5 * (z1 - z0), local.m[2][3] = 0.5 * (z0 + z1);
    RadFace f;
    f.kind = RadFaceKind::Flat;
    f.solid = (int32_t)prim, f.material = p.material;
    f.m = compose(p.world_from_object, local), f.inv = f.m.inverse();
    const Vec3 u(f.m.m[0][0], f.m.m[1][0], f.m.m[2][0]), v(f.m.m[0][2], f.m.m[1][2], f.m.m[2][2]);
    add_face(scene, f, 2 * length(u), 2 * length(v), patch);
    solid_mesh[prim] = RadSolid::Plane;
    return true;
}

}  // namespace rt
