#include "csg/csg.h"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace rt {
namespace {

struct Event {
    double t;
    Vec3 n;  // outward normal in the leaf's frame
    uint32_t leaf;
    uint32_t triangle;
    bool entering;
    bool operator<(const Event& e) const {
        if (t != e.t) return t < e.t;
        if (leaf != e.leaf) return leaf < e.leaf;
        return entering && !e.entering;  // a tangent touch enters, then leaves
    }
};

// Every crossing of a closed mesh along the line: repeated closest-hit queries on the
// mesh's own BVH, each starting just past the last. Entering and leaving alternate
// (the line starts outside), which also copes with inconsistently wound faces.
void mesh_crossings(const CsgLeaf& leaf, uint32_t index, const Vec3& o, const Vec3& d, std::vector<Event>& out) {
    const Bounds3& b = leaf.mesh->mesh().bounds;
    double t0 = -INFINITY, t1 = INFINITY;
    for (int a = 0; a < 3; ++a) {
        double pad = 1e-6 * (b.hi[a] - b.lo[a]) + 1e-9;
        double a0, a1, s0, s1;
        if (!slab_interval(o[a], d[a], b.lo[a] - pad, b.hi[a] + pad, a0, a1, s0, s1)) return;
        t0 = std::max(t0, a0);
        t1 = std::min(t1, a1);
    }
    if (!(t0 <= t1) || !std::isfinite(t0)) return;
    double len = length(d);
    Vec3 u = d / len;
    double extent = length(b.hi - b.lo);
    double s_start = t0 * len - 1e-3 * extent;
    Vec3 org = o + u * s_start;
    double s_end = (t1 * len - s_start) + 1e-3 * extent;
    double step = 1e-6 * extent;
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    double tnear = 0;
    int k = 0;
    for (int guard = 0; guard < 100000; ++guard) {
        RTCRayHit rh;
        rh.ray.org_x = (float)org.x;
        rh.ray.org_y = (float)org.y;
        rh.ray.org_z = (float)org.z;
        rh.ray.dir_x = (float)u.x;
        rh.ray.dir_y = (float)u.y;
        rh.ray.dir_z = (float)u.z;
        rh.ray.tnear = (float)tnear;
        rh.ray.tfar = (float)s_end;
        rh.ray.time = 0;
        rh.ray.mask = 0xffffffffu;
        rh.ray.id = 0;
        rh.ray.flags = 0;
        rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
        rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
        rtcIntersect1(leaf.mesh_bvh, &ctx, &rh);
        if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) break;
        double s = rh.ray.tfar;
        Vec3 n(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z);
        bool entering = k % 2 == 0;
        if ((dot(n, u) < 0) != entering) n = -n;
        out.push_back({(s_start + s) / len, n, index, rh.hit.primID, entering});
        ++k;
        tnear = s + step;
    }
    if (k % 2) out.pop_back();  // an open mesh or a lost crossing: ignore the odd one
}

// Crossings of one leaf along the line given in the solid's frame; returns whether the
// line starts inside the leaf (only a half-space can).
bool leaf_crossings(const CsgLeaf& leaf, uint32_t index, const Vec3& o_csg, const Vec3& d_csg,
                    std::vector<Event>& out) {
    Vec3 o = leaf.leaf_from_csg.point(o_csg), d = leaf.leaf_from_csg.vector(d_csg);
    if (leaf.mesh) {
        mesh_crossings(leaf, index, o, d, out);
        return false;
    }
    const double* q = leaf.params.data();
    return with_shape(
        leaf.kind,
        [&](auto s) {
            return decltype(s)::each_crossing(q, o, d, [&](double t, const Vec3& n, bool entering) {
                out.push_back({t, n, index, 0, entering});
            });
        },
        [] { return false; });
}

bool eval(const CsgTree& tree, int32_t node, const std::vector<uint8_t>& inside) {
    const CsgNodeRec& r = tree.nodes[node];
    if (r.op < 0) return inside[r.a] != 0;
    bool a = eval(tree, r.a, inside);
    switch ((CsgOp)r.op) {
        case CsgOp::Union:
            return a || eval(tree, r.b, inside);
        case CsgOp::Intersection:
            return a && eval(tree, r.b, inside);
        case CsgOp::Difference:
            return a && !eval(tree, r.b, inside);
        case CsgOp::Leaf:
            break;  // handled above
    }
    return false;
}

// A leaf's box in the solid's frame (a half-space's clipped to kPlaneExtent, for bounds only).
Bounds3 leaf_bounds(const CsgLeaf& leaf) {
    Vec3 lo, hi;
    if (leaf.mesh) {
        lo = leaf.mesh->mesh().bounds.lo;
        hi = leaf.mesh->mesh().bounds.hi;
    } else {
        with_shape(
            leaf.kind, [&](auto s) { decltype(s)::csg_bounds(leaf.params.data(), lo, hi); }, [] {});
    }
    return transform_bounds(leaf.csg_from_leaf, lo, hi);
}

// Whether the line o + t d passes through the box (padded against rounding).
bool line_meets(const Bounds3& b, const Vec3& o, const Vec3& d) {
    double t0 = -INFINITY, t1 = INFINITY;
    for (int a = 0; a < 3; ++a) {
        double pad = 1e-6 * (b.hi[a] - b.lo[a]) + 1e-9 * std::max(std::fabs(b.lo[a]), std::fabs(b.hi[a]));
        double a0, a1, s0, s1;
        if (!slab_interval(o[a], d[a], b.lo[a] - pad, b.hi[a] + pad, a0, a1, s0, s1)) return false;
        t0 = std::max(t0, a0);
        t1 = std::min(t1, a1);
    }
    return t0 <= t1;
}

Bounds3 node_bounds(const CsgTree& tree, int32_t node, int depth) {
    if (depth > 10000) throw std::invalid_argument("CSG tree too deep or cyclic");
    const CsgNodeRec& r = tree.nodes[node];
    if (r.op < 0) return tree.leaves[r.a].bounds;
    Bounds3 a = node_bounds(tree, r.a, depth + 1), b = node_bounds(tree, r.b, depth + 1);
    switch ((CsgOp)r.op) {
        case CsgOp::Union:
            a.extend(b.lo);
            a.extend(b.hi);
            return a;
        case CsgOp::Intersection:
            return Bounds3{{std::max(a.lo.x, b.lo.x), std::max(a.lo.y, b.lo.y), std::max(a.lo.z, b.lo.z)},
                           {std::min(a.hi.x, b.hi.x), std::min(a.hi.y, b.hi.y), std::min(a.hi.z, b.hi.z)}};
        case CsgOp::Difference:
        case CsgOp::Leaf:  // handled above
            return a;
    }
    return a;
}

}  // namespace

void csg_prepare(CsgTree& tree) {
    int32_t nn = (int32_t)tree.nodes.size(), nl = (int32_t)tree.leaves.size();
    if (tree.root < 0 || tree.root >= nn) throw std::invalid_argument("CSG root out of range");
    for (const CsgNodeRec& r : tree.nodes) {
        if (r.op < 0 ? (r.a < 0 || r.a >= nl) : (r.op > 2 || r.a < 0 || r.a >= nn || r.b < 0 || r.b >= nn))
            throw std::invalid_argument("CSG node refers out of range");
    }
    for (CsgLeaf& leaf : tree.leaves) {
        if (leaf.mesh) {
            leaf.mesh_bvh = leaf.mesh->bvh();
        } else if (!shape_is_solid(leaf.kind) || (int)leaf.params.size() < shape_param_count(leaf.kind) ||
                   (int)leaf.params.size() < shape_params_length(leaf.kind, leaf.params.data())) {
            throw std::invalid_argument("CSG leaf of kind " + std::to_string((int)leaf.kind) + " is not a solid");
        }
        leaf.leaf_from_csg = leaf.csg_from_leaf.inverse();
        leaf.bounds = leaf_bounds(leaf);
        leaf.cull = leaf.mesh || with_shape(
                                     leaf.kind, [](auto s) { return decltype(s)::bounded; }, [] { return true; });
    }
    tree.bounds = node_bounds(tree, tree.root, 0);
    // An empty intersection: a point box, never entered by the sweep anyway.
    if (!(tree.bounds.lo.x <= tree.bounds.hi.x && tree.bounds.lo.y <= tree.bounds.hi.y &&
          tree.bounds.lo.z <= tree.bounds.hi.z))
        tree.bounds = Bounds3{{0, 0, 0}, {0, 0, 0}};
}

bool csg_intersect(const CsgTree& tree, const Vec3& o, const Vec3& d, double tmin, double tmax, double& t_hit,
                   Vec3& n_obj, SubHit& sub) {
    // Scratch kept per thread: the callbacks run on every worker at once.
    thread_local std::vector<Event> events;
    thread_local std::vector<uint8_t> inside;
    events.clear();
    inside.assign(tree.leaves.size(), 0);
    for (uint32_t i = 0; i < tree.leaves.size(); ++i) {
        const CsgLeaf& leaf = tree.leaves[i];
        // Many-leaf solids (a plain node's whole subtree as an operand) solve only the
        // leaves the line passes near.
        if (leaf.cull && !line_meets(leaf.bounds, o, d)) continue;
        inside[i] = leaf_crossings(leaf, i, o, d, events);
    }
    if (events.empty()) return false;
    std::sort(events.begin(), events.end());
    bool state = eval(tree, tree.root, inside);
    size_t i = 0, n = events.size();
    while (i < n) {
        double t0 = events[i].t;
        if (t0 >= tmax) return false;
        double eps = kCsgCoincident * std::max(1.0, std::fabs(t0));
        size_t j = i, owner = i;
        for (; j < n && events[j].t - t0 <= eps; ++j) {
            inside[events[j].leaf] = events[j].entering;
            if (events[j].leaf < events[owner].leaf) owner = j;
        }
        bool next = eval(tree, tree.root, inside);
        if (next != state) {
            const Event& e = events[owner];
            if (e.t > tmin && e.t < tmax) {
                const CsgLeaf& leaf = tree.leaves[e.leaf];
                bool flip = e.entering != next;
                Vec3 nc = leaf.leaf_from_csg.transposed_vector(e.n);
                t_hit = e.t;
                n_obj = flip ? -nc : nc;
                sub.leaf = e.leaf;
                sub.flipped = flip;
                sub.triangle = e.triangle;
                return true;
            }
            state = next;
        }
        i = j;
    }
    return false;
}

}  // namespace rt
