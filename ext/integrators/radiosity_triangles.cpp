// A mesh instance's faces in the radiosity mesh (radiosity_mesh.h). A mesh as coarse as the
// patch size is a face pair a triangle, cut into patches and subdivided like any surface.
// A finer one would be a pair a triangle however small its triangles, and shooting grows
// with the square of the patches (a finely tessellated vase took minutes), so it is cut
// into clusters instead: triangles facing about one way (the axis nearest their normal)
// and near each other (halved at the median along the widest extent) until a cluster has
// about patch_size^2 of area; a small mesh is one cluster. A cluster is one patch with one
// value (never subdivided): it receives at four points inside its triangles and shoots
// from points spread over them by area, so the mesh takes part in the solution at the
// cost of its area, not of its triangles. Bezier patches become triangles (8 x 8 cells a
// patch) and then clusters the same way.
#include <algorithm>
#include <cmath>

#include "integrators/radiosity_clusters.h"
#include "shapes/bezier.h"

namespace rt {

namespace {

constexpr double kTrianglesPerPatchArea = 4;  // a finer mesh is cut into clusters
constexpr int kBezierCells = 8;               // a Bezier patch's cells along u and v, two triangles each
constexpr double kOneCluster = 2;             // a fine mesh of at most this many patches' area is one cluster

// Splits tris[begin, end) at the median centroid along its widest extent until a part
// holds at most `target` of area (or one triangle); each part's range goes to `out`.
void halve(std::vector<ClusterPiece>& tris, size_t begin, size_t end, double target,
           std::vector<std::pair<size_t, size_t>>& out) {
    double area = 0;
    Vec3 lo(INFINITY, INFINITY, INFINITY), hi = -lo;
    for (size_t k = begin; k < end; ++k) {
        const Vec3& c = tris[k].centre;
        area += tris[k].area;
        lo = {std::min(lo.x, c.x), std::min(lo.y, c.y), std::min(lo.z, c.z)};
        hi = {std::max(hi.x, c.x), std::max(hi.y, c.y), std::max(hi.z, c.z)};
    }
    if (end - begin <= 1 || !(area > target)) return out.push_back({begin, end});
    const Vec3 e = hi - lo;
    const int axis = e.x >= e.y && e.x >= e.z ? 0 : (e.y >= e.z ? 1 : 2);
    const size_t mid = begin + (end - begin) / 2;
    // Ties broken by the triangle's index: the same parts on every machine.
    std::nth_element(tris.begin() + (long)begin, tris.begin() + (long)mid, tris.begin() + (long)end,
                     [axis](const ClusterPiece& a, const ClusterPiece& b) {
                         const double x = a.centre[axis], y = b.centre[axis];
                         return x < y || (x == y && a.id < b.id);
                     });
    halve(tris, begin, mid, target, out);
    halve(tris, mid, end, target, out);
}

// Triangle q of corners a, b, c (its front: the right-hand normal, or the other side
// where the transform mirrors), numbered id.
void triangle(ClusterPiece& q, const Vec3& a, const Vec3& b, const Vec3& c, bool flip, uint32_t id) {
    q.c[0] = a, q.c[1] = b, q.c[2] = c;
    Vec3 n = cross(b - a, c - a);
    const double len = length(n);
    q.area = 0.5 * len, q.id = id;
    q.n = len > 0 ? n / len : Vec3(0, 1, 0);
    if (flip) q.n = -q.n;
    q.centre = (a + b + c) / 3.0;
}

}  // namespace

void add_clusters(RadiosityMesh& m, const Scene& scene, size_t solid, std::vector<ClusterPiece>& tris, double area,
                  double patch, bool two_sided) {
    m.solid_mesh[solid] = RadSolid::MeshClusters;
    // Clusters: by material, then by the axis nearest each normal (six ways), then by
    // place; a small solid (a cup, a figure) is one cluster a material, its samples'
    // normals telling where it sends light.
    auto facing = [](const Vec3& n) {
        const double a[3] = {std::fabs(n.x), std::fabs(n.y), std::fabs(n.z)};
        const int axis = a[0] >= a[1] && a[0] >= a[2] ? 0 : (a[1] >= a[2] ? 1 : 2);
        return 2 * axis + (n[axis] < 0 ? 1 : 0);
    };
    std::stable_sort(tris.begin(), tris.end(),
                     [](const ClusterPiece& a, const ClusterPiece& b) { return a.material < b.material; });
    std::vector<std::pair<size_t, size_t>> parts;
    for (size_t mb = 0; mb < tris.size();) {
        size_t me = mb;
        double own = 0;  // this material's area (all of it for a mesh)
        for (; me < tris.size() && tris[me].material == tris[mb].material; ++me) own += tris[me].area;
        if (me - mb == tris.size()) own = area;
        if (own <= kOneCluster * patch * patch) {
            parts.push_back({mb, me});
        } else {
            std::stable_sort(tris.begin() + (long)mb, tris.begin() + (long)me,
                             [&](const ClusterPiece& a, const ClusterPiece& b) { return facing(a.n) < facing(b.n); });
            for (size_t b = mb; b < me;) {
                size_t e = b;
                while (e < me && facing(tris[e].n) == facing(tris[b].n)) ++e;
                halve(tris, b, e, patch * patch, parts);
                b = e;
            }
        }
        mb = me;
    }
    m.cluster_of[solid].assign(tris.size(), 0);
    for (const auto& [b, e] : parts) {
        RadFace f;
        f.kind = RadFaceKind::Cluster;
        f.solid = (int32_t)solid, f.material = tris[b].material;
        f.tri0 = (uint32_t)m.cluster_tris.size(), f.tris = (uint32_t)(e - b);
        for (size_t q = b; q < e; ++q) f.area += tris[q].area, f.lift = std::max(f.lift, 2 * tris[q].lift);
        double sum = 0;
        for (size_t q = b; q < e; ++q) {
            const ClusterPiece& t = tris[q];
            sum += t.area;
            RadClusterTri c;
            for (int i = 0; i < 3; ++i) c.c[i] = t.c[i];
            c.n = t.n, c.cdf = q + 1 == e ? 1.0 : sum / f.area;
            m.cluster_tris.push_back(c);
            // (Degenerate triangles only: never hit, nothing to carry.)
            m.cluster_of[solid][t.id] = f.area > 0 ? (uint32_t)m.faces.size() : UINT32_MAX;
        }
        if (!(f.area > 0)) continue;
        for (bool back : {false, true}) {
            if (back && !two_sided) break;
            f.back = back;
            m.add_face(scene, f, 0, 0, patch);  // one patch
        }
    }
}

bool RadiosityMesh::add_mesh(const Scene& scene, size_t k, double patch) {
    const MeshInstance& inst = scene.instances()[k];
    const size_t solid = scene.analytic().prims.size() + k;
    const Mesh& mesh = inst.shape->mesh();
    const Affine& w = inst.world_from_object;
    const bool flip = w.determinant() < 0;
    std::vector<ClusterPiece> tris(mesh.triangle_count());
    double area = 0;
    for (size_t t = 0; t < tris.size(); ++t) {
        Vec3 c[3];
        for (int k = 0; k < 3; ++k) {
            const float* p = &mesh.positions[3 * mesh.triangles[3 * t + k]];
            c[k] = w.point({p[0], p[1], p[2]});
        }
        triangle(tris[t], c[0], c[1], c[2], flip, (uint32_t)t);
        area += tris[t].area;
    }
    if (tris.empty()) return false;
    const bool emits = scene.materials[inst.material].emissive();
    // Meshed triangle by triangle: at most kTrianglesPerPatchArea triangles a patch's
    // area, or an emitter (its patches are where its light leaves from). (With no patch
    // size yet, the build that finds the scene's size, a mesh is one cluster: its
    // triangles are not copied into faces, a few hundred bytes each.)
    if (emits || (double)tris.size() <= kTrianglesPerPatchArea * std::max(1.0, area / (patch * patch))) {
        solid_mesh[solid] = RadSolid::Mesh;
        for (const ClusterPiece& q : tris) {
            RadFace f;
            f.kind = RadFaceKind::Triangle;
            f.solid = (int32_t)solid, f.material = inst.material;
            for (int c = 0; c < 3; ++c) f.c[c] = q.c[c];
            const double lu = std::max(length(f.c[1] - f.c[0]), length(f.c[2] - f.c[0]));
            for (bool back : {false, true}) {
                f.back = back;
                add_face(scene, f, lu, length(f.c[2] - f.c[1]), patch);
                faces.back().n = back ? -q.n : q.n;
            }
        }
        return true;
    }
    for (ClusterPiece& q : tris) q.material = inst.material;
    add_clusters(*this, scene, solid, tris, area, patch);
    return true;
}

void RadiosityMesh::add_bezier(const Scene& scene, size_t prim, double patch) {
    const AnalyticPrim& p = scene.analytic().prims[prim];
    const double* q = scene.analytic().params_of(p);
    const int count = (int)q[0], n = kBezierCells;
    const Affine& w = p.world_from_object;
    const bool flip = w.determinant() < 0;
    BezierSolid& b = bezier_of[prim];
    b.params.assign(q, q + BezierShape::param_count(q));
    b.m = w, b.inv = w.inverse();
    std::vector<ClusterPiece> tris((size_t)count * 2 * n * n);
    std::vector<Vec3> grid((n + 1) * (n + 1));
    double area = 0;
    for (int k = 0; k < count; ++k) {
        const double* cp = q + 1 + (size_t)kBezierEntry * k;
        for (int j = 0; j <= n; ++j)
            for (int i = 0; i <= n; ++i) grid[j * (n + 1) + i] = w.point(bezier_eval(cp, (double)i / n, (double)j / n));
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i) {  // u along i, v along j: the front is along Pu x Pv
                const Vec3 &a = grid[j * (n + 1) + i], &c = grid[(j + 1) * (n + 1) + i + 1];
                const uint32_t id = (uint32_t)(2 * ((size_t)k * n * n + j * n + i));
                triangle(tris[id], a, grid[j * (n + 1) + i + 1], c, flip, id);
                triangle(tris[id + 1], a, c, grid[(j + 1) * (n + 1) + i], flip, id + 1);
                // The chord's distance from the patch at each triangle's centroid.
                for (int h = 0; h < 2; ++h) {
                    const double u = (i + (h ? 1.0 : 2.0) / 3) / n, v = (j + (h ? 2.0 : 1.0) / 3) / n;
                    tris[id + h].lift = length(w.point(bezier_eval(cp, u, v)) - tris[id + h].centre);
                }
                area += tris[id].area + tris[id + 1].area;
            }
    }
    for (ClusterPiece& t : tris) t.material = p.material;
    add_clusters(*this, scene, prim, tris, area, patch);
    solid_mesh[prim] = RadSolid::BezierClusters;
}

bool RadiosityMesh::locate_bezier(int32_t solid, const Vec3& p, const Vec3& n, bool front, uint32_t& f) const {
    const BezierSolid& b = bezier_of[solid];
    const double* q = b.params.data();
    const Vec3 no = b.m.transposed_vector(n);  // the object normal's direction (either way)
    const Vec3 po = b.inv.point(p), dir = no * (1.0 / std::max(length(no), 1e-300));
    Vec3 lo, hi, nn;
    BezierShape::bounds(q, lo, hi);
    const double eps = 1e-6 * length(hi - lo) + 1e-300;  // as BezierShape::uv finds a hit's (u, v)
    double t, st[2] = {0.5, 0.5};
    int which = 0;
    if (!bezier_intersect(q, po + dir * eps, dir * -1.0, 0.0, 2 * eps, t, nn, st, &which)) return false;
    const int m = kBezierCells;
    const int i = std::clamp((int)(st[0] * m), 0, m - 1), j = std::clamp((int)(st[1] * m), 0, m - 1);
    const double a = st[0] * m - i, c = st[1] * m - j;  // in the cell: below its diagonal or above
    const size_t id = 2 * ((size_t)which * m * m + j * m + i) + (c > a ? 1 : 0);
    if (id >= cluster_of[solid].size() || cluster_of[solid][id] == UINT32_MAX) return false;
    f = cluster_of[solid][id] + (front ? 0 : 1);
    return true;
}

const RadClusterTri& RadiosityMesh::cluster_at(const RadFace& f, double s, double& r) const {
    const RadClusterTri* first = cluster_tris.data() + f.tri0;
    const RadClusterTri* last = first + f.tris - 1;
    // The first triangle whose share reaches s.
    const RadClusterTri* c =
        std::lower_bound(first, last, s, [](const RadClusterTri& t, double x) { return t.cdf < x; });
    const double lo = c == first ? 0.0 : (c - 1)->cdf;
    r = c->cdf > lo ? std::clamp((s - lo) / (c->cdf - lo), 0.0, 1.0) : 0.5;
    return *c;
}

}  // namespace rt
