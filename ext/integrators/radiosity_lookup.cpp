// The radiosity mesh's lookups (radiosity_mesh.h), what the camera pass asks of the
// solution at a hit: the face and (s, t) of the hit, the leaf element holding it, and the
// irradiance there.
#include <algorithm>
#include <cmath>

#include "integrators/radiosity_mesh.h"

namespace rt {

namespace {

// The angle of (x, z) about the y axis, as a share of a turn in [0, 1).
double angle_of(double x, double z) {
    double phi = std::atan2(z, x);
    if (phi < 0) phi += 2 * M_PI;
    return phi / (2 * M_PI);
}

}  // namespace

uint32_t RadiosityMesh::leaf(uint32_t fi, double s, double t, double& a, double& b, uint32_t* hint) const {
    const RadFace& f = faces[fi];
    const double x = std::clamp(s, 0.0, 1.0) * f.width(), y = std::clamp(t, 0.0, 1.0) * f.height();
    uint32_t n;
    // The leaf a descent would reach holds (x, y) in its half-open square; a point on the
    // face's far edge (x = width) is left to the descent, which clamps it.
    const RadNode* h = hint && *hint < nodes.size() ? &nodes[*hint] : nullptr;
    if (h && h->face == fi && h->child < 0 && x >= h->i0 && x < h->i0 + h->size && y >= h->j0 && y < h->j0 + h->size) {
        n = *hint;
    } else {
        uint32_t pa = std::min((uint32_t)(x / kFine), f.nu - 1), pb = std::min((uint32_t)(y / kFine), f.nv - 1);
        n = f.first + pb * f.nu + pa;
    }
    while (nodes[n].child >= 0) {
        const RadNode& nd = nodes[n];
        const double h = 0.5 * nd.size;
        const uint32_t k = (x >= nd.i0 + h ? 1u : 0u) + (y >= nd.j0 + h ? 2u : 0u);
        n = (uint32_t)nd.child + k;
    }
    const RadNode& nd = nodes[n];
    a = std::clamp((x - nd.i0) / nd.size, 0.0, 1.0);
    b = std::clamp((y - nd.j0) / nd.size, 0.0, 1.0);
    if (hint) *hint = n;
    return n;
}

Vec3 RadiosityMesh::irradiance(uint32_t f, double s, double t, uint32_t* hint, RadPart part) const {
    double a, b;
    const RadNode& nd = nodes[leaf(f, s, t, a, b, hint)];
    Vec3 e[4];
    for (int k = 0; k < 4; ++k) {
        const RadVertex& v = vertices[nd.v[k]];
        e[k] = part == RadPart::All ? v.E : v.E - (part == RadPart::Indirect ? v.Ed : v.Ep);
    }
    if (faces[f].kind == RadFaceKind::Cluster) return (e[0] + e[1] + e[2] + e[3]) * 0.25;  // one value: the mean
    return (e[0] * (1 - a) + e[1] * a) * (1 - b) + (e[2] * (1 - a) + e[3] * a) * b;
}

bool RadiosityMesh::locate(int32_t solid, const Vec3& p, const Vec3& n, bool front, unsigned prim, float u, float v,
                           uint32_t& f, double& s, double& t) const {
    if (solid < 0 || (size_t)solid >= solid_count.size() || solid_count[solid] == 0) return false;
    const uint32_t first = solid_first[solid], count = solid_count[solid];
    const RadSolid made = solid_mesh[solid];
    if (made == RadSolid::BezierClusters) return s = t = 0.5, locate_bezier(solid, p, n, front, f);
    if (made == RadSolid::Sampled) return s = t = 0.5, front && locate_sampled(solid, p, n, f);
    if (made == RadSolid::Plane) {  // its face under the scene, from above
        const Vec3 q = faces[first].inv.point(p);
        f = first, s = 0.5 * (q.x + 1), t = 0.5 * (q.z + 1);
        return front && s >= 0 && s <= 1 && t >= 0 && t <= 1;
    }
    if (made == RadSolid::MeshClusters) {
        if (prim >= cluster_of[solid].size() || cluster_of[solid][prim] == UINT32_MAX) return false;
        f = cluster_of[solid][prim] + (front ? 0 : 1), s = t = 0.5;
        return true;
    }
    if (made == RadSolid::Mesh) {
        f = first + 2 * prim + (front ? 0 : 1);
        if (f >= first + count) return false;
        s = (double)u + (double)v;
        t = s > 0 ? (double)v / s : 0.0;
        return true;
    }
    const RadFace& f0 = faces[first];
    if (f0.kind == RadFaceKind::Sphere) {
        Vec3 q = normalize(f0.inv.point(p));
        f = first, s = std::acos(std::clamp(q.y, -1.0, 1.0)) / M_PI, t = angle_of(q.x, q.z);
        return true;
    }
    if (f0.kind == RadFaceKind::Torus) {  // the angles around the axis and around the tube
        const Vec3 q = f0.inv.point(p);
        const double rho = std::sqrt(q.x * q.x + q.z * q.z);
        f = first, s = angle_of(rho - 1.0, q.y), t = angle_of(q.x, q.z);
        return true;
    }
    if (f0.kind == RadFaceKind::Lathe) {  // a cylinder or cone: its side or the cap nearest the point
        const Vec3 q = f0.inv.point(p);
        const double y = std::clamp(q.y, -1.0, 1.0), sa = 0.5 * (y + 1);
        const double r = f0.r0 + (f0.r1 - f0.r0) * sa, rho = std::sqrt(q.x * q.x + q.z * q.z);
        double best = std::fabs(rho - r);
        f = first, s = sa, t = angle_of(q.x, q.z);
        for (uint32_t k = first + 1; k < first + count; ++k) {
            const Vec3 c = faces[k].inv.point(p);  // the cap's own frame: the unit disc at y = 0
            if (std::fabs(c.y) < best) best = std::fabs(c.y), f = k, s = std::min(1.0, rho), t = angle_of(c.x, c.z);
        }
        return true;
    }
    if (count == 2) {  // a rectangle or disc: the side the ray came from
        f = first + (front ? 0 : 1);
        Vec3 q = faces[f].inv.point(p);
        if (faces[f].kind == RadFaceKind::Flat) {
            s = 0.5 * (q.x + 1), t = 0.5 * (q.z + 1);
        } else {
            s = std::sqrt(q.x * q.x + q.z * q.z), t = angle_of(q.x, q.z);
        }
        return true;
    }
    // A box: the face nearest the point.
    double best = INFINITY;
    for (uint32_t k = first; k < first + count; ++k) {
        Vec3 q = faces[k].inv.point(p);
        double qs = std::clamp(0.5 * (q.x + 1), 0.0, 1.0), qt = std::clamp(0.5 * (q.z + 1), 0.0, 1.0);
        double d = length(point(faces[k], qs, qt) - p);
        if (d < best) best = d, f = k, s = qs, t = qt;
    }
    return true;
}

}  // namespace rt
