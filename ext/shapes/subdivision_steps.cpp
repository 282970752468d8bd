// The refinement rules and limit masks of Catmull-Clark and Loop subdivision
// (shapes/subdivision.h, subdivision_topology.h).
//
// The masks (limit positions and the two tangents whose cross product is the normal) are the
// left eigenvectors of the step's matrix on a vertex's ring. Catmull-Clark interior, valence
// n: Halstead, Kass and DeRose (1993). Loop interior: Loop (1987), his original weights. On
// a boundary: the cubic B-spline's along it, and across it boundary_cross_tangent's, derived
// for these rules.
#include <cmath>

#include "shapes/subdivision_topology.h"

namespace rt::subdiv {

namespace {

// Per-vertex sums over a level's edges: the midpoints (Catmull-Clark) or far ends (Loop) of
// the edges at each vertex, their count, and the two boundary neighbours' sum and count.
struct EdgeSums {
    std::vector<Vec3> ends, boundary;
    std::vector<uint32_t> n, nb;
};

EdgeSums edge_sums(const Level& L, bool midpoints) {
    const Topology& t = L.t;
    size_t nv = L.p.size();
    EdgeSums s{std::vector<Vec3>(nv), std::vector<Vec3>(nv), std::vector<uint32_t>(nv, 0),
               std::vector<uint32_t>(nv, 0)};
    for (uint32_t e = 0; e < t.edges(); ++e) {
        uint32_t c = t.edge_corner[e], a = t.vert[c], b = t.vert[t.next(c)];
        const Vec3 &pa = L.p[a], &pb = L.p[b];
        s.ends[a] += midpoints ? (pa + pb) * 0.5 : pb;
        s.ends[b] += midpoints ? (pa + pb) * 0.5 : pa;
        ++s.n[a];
        ++s.n[b];
        if (t.twin[c] == kNone) {
            s.boundary[a] += pb;
            s.boundary[b] += pa;
            ++s.nb[a];
            ++s.nb[b];
        }
    }
    return s;
}

// A boundary vertex's new position: the cubic B-spline rule (a + 6v + b) / 8; a corner (a
// vertex with one face: its two edges are both boundary edges) stays where it is.
Vec3 boundary_vertex(const EdgeSums& s, const Vec3& p, uint32_t v) {
    return s.n[v] == 2 ? p : (s.boundary[v] + p * 6.0) * 0.125;
}

// Refinement keeps the face-varying (u, v) linear inside each old face.
void corner_uv(const Level& L, uint32_t c, double w, double* out) {
    out[0] += w * L.uv[2 * c];
    out[1] += w * L.uv[2 * c + 1];
}

}  // namespace

Level catmull_clark_step(const Level& L) {
    const Topology& t = L.t;
    const uint32_t nv = (uint32_t)L.p.size(), ne = t.edges(), nf = t.faces;
    Level R;
    R.p.resize((size_t)nv + ne + nf);
    Vec3* F = R.p.data() + nv + ne;
    for (uint32_t f = 0; f < nf; ++f) {
        Vec3 sum;
        for (uint32_t c = t.begin(f); c < t.end(f); ++c) sum += L.p[t.vert[c]];
        F[f] = sum / (double)(t.end(f) - t.begin(f));
    }
    for (uint32_t e = 0; e < ne; ++e) {
        uint32_t c = t.edge_corner[e], o = t.twin[c];
        Vec3 ends = L.p[t.vert[c]] + L.p[t.vert[t.next(c)]];
        R.p[nv + e] = o == kNone ? ends * 0.5 : (ends + F[t.face(c)] + F[t.face(o)]) * 0.25;
    }
    EdgeSums s = edge_sums(L, true);
    std::vector<Vec3> faces_at(nv);
    for (uint32_t c = 0; c < (uint32_t)t.vert.size(); ++c) faces_at[t.vert[c]] += F[t.face(c)];
    for (uint32_t v = 0; v < nv; ++v) {
        const uint32_t n = s.n[v];
        if (s.nb[v])
            R.p[v] = boundary_vertex(s, L.p[v], v);
        else if (n == 0)
            R.p[v] = L.p[v];
        else  // (Q + 2R + (n - 3) v) / n: Q the mean of the face points, R of the edge midpoints
            R.p[v] = (faces_at[v] / (double)n + s.ends[v] * (2.0 / n) + L.p[v] * (n - 3.0)) / (double)n;
    }
    // A quad at every old corner c: c's vertex, its out edge's point, the face point, its in edge's point.
    Topology& r = R.t;
    const uint32_t nc = (uint32_t)t.vert.size();
    r.size = 4;
    r.faces = nc;
    r.vert.resize(4 * (size_t)nc);
    r.twin.resize(4 * (size_t)nc);
    const bool uv = !L.uv.empty();
    if (uv) {
        R.uv.assign(8 * (size_t)nc, 0.0);
        R.face_uv.resize(nc);
    }
    for (uint32_t c = 0; c < nc; ++c) {
        const uint32_t f = t.face(c), pc = t.prev(c), nx = t.next(c), q = 4 * c;
        r.vert[q] = t.vert[c];
        r.vert[q + 1] = nv + t.edge[c];
        r.vert[q + 2] = nv + ne + f;
        r.vert[q + 3] = nv + t.edge[pc];
        r.twin[q] = t.twin[c] == kNone ? kNone : 4 * t.next(t.twin[c]) + 3;
        r.twin[q + 1] = 4 * nx + 2;
        r.twin[q + 2] = 4 * pc + 1;
        r.twin[q + 3] = t.twin[pc] == kNone ? kNone : 4 * t.twin[pc];
        if (uv) {
            double* o = &R.uv[2 * (size_t)q];
            corner_uv(L, c, 1.0, o);
            corner_uv(L, c, 0.5, o + 2);
            corner_uv(L, nx, 0.5, o + 2);
            const uint32_t k = t.end(f) - t.begin(f);
            for (uint32_t d = t.begin(f); d < t.end(f); ++d) corner_uv(L, d, 1.0 / k, o + 4);
            corner_uv(L, pc, 0.5, o + 6);
            corner_uv(L, c, 0.5, o + 6);
            R.face_uv[c] = L.face_uv[f];
        }
    }
    r.number_edges();
    return R;
}

Level loop_step(const Level& L) {
    const Topology& t = L.t;
    const uint32_t nv = (uint32_t)L.p.size(), ne = t.edges(), nf = t.faces;
    Level R;
    R.p.resize((size_t)nv + ne);
    for (uint32_t e = 0; e < ne; ++e) {
        uint32_t c = t.edge_corner[e], o = t.twin[c];
        Vec3 ends = L.p[t.vert[c]] + L.p[t.vert[t.next(c)]];
        R.p[nv + e] =
            o == kNone ? ends * 0.5 : ends * 0.375 + (L.p[t.vert[t.prev(c)]] + L.p[t.vert[t.prev(o)]]) * 0.125;
    }
    EdgeSums s = edge_sums(L, false);
    for (uint32_t v = 0; v < nv; ++v) {
        const uint32_t n = s.n[v];
        if (s.nb[v]) {
            R.p[v] = boundary_vertex(s, L.p[v], v);
        } else if (n == 0) {
            R.p[v] = L.p[v];
        } else {
            const double a = 0.375 + 0.25 * std::cos(2 * kPi / n), beta = (0.625 - a * a) / n;
            R.p[v] = L.p[v] * (1.0 - n * beta) + s.ends[v] * beta;
        }
    }
    // Four triangles an old one: one at each corner k (its vertex, its out edge's point, its
    // in edge's point), and the middle one of the three edge points.
    Topology& r = R.t;
    r.size = 3;
    r.faces = 4 * nf;
    r.vert.resize(12 * (size_t)nf);
    r.twin.resize(12 * (size_t)nf);
    const bool uv = !L.uv.empty();
    if (uv) {
        R.uv.assign(24 * (size_t)nf, 0.0);
        R.face_uv.resize(4 * (size_t)nf);
    }
    for (uint32_t f = 0; f < nf; ++f) {
        const uint32_t base = 12 * f, mid = base + 9;
        for (uint32_t k = 0; k < 3; ++k) {
            const uint32_t c = 3 * f + k, pc = 3 * f + (k + 2) % 3, q = base + 3 * k;
            r.vert[q] = t.vert[c];
            r.vert[q + 1] = nv + t.edge[c];
            r.vert[q + 2] = nv + t.edge[pc];
            r.vert[mid + k] = nv + t.edge[c];
            const uint32_t o = t.twin[c], po = t.twin[pc];
            r.twin[q] = o == kNone ? kNone : 12 * (o / 3) + 3 * ((o % 3 + 1) % 3) + 2;
            r.twin[q + 1] = mid + (k + 2) % 3;
            r.twin[q + 2] = po == kNone ? kNone : 12 * (po / 3) + 3 * (po % 3);
            r.twin[mid + k] = base + 3 * ((k + 1) % 3) + 1;
            if (uv) {
                double* o2 = &R.uv[2 * (size_t)q];
                const uint32_t nx = 3 * f + (k + 1) % 3;
                corner_uv(L, c, 1.0, o2);
                corner_uv(L, c, 0.5, o2 + 2);
                corner_uv(L, nx, 0.5, o2 + 2);
                corner_uv(L, pc, 0.5, o2 + 4);
                corner_uv(L, c, 0.5, o2 + 4);
                corner_uv(L, c, 0.5, &R.uv[2 * (size_t)(mid + k)]);
                corner_uv(L, nx, 0.5, &R.uv[2 * (size_t)(mid + k)]);
                R.face_uv[4 * f + k] = L.face_uv[f];
            }
        }
        if (uv) R.face_uv[4 * f + 3] = L.face_uv[f];
    }
    r.number_edges();
    return R;
}

// The limit position and normal of the vertex whose fan is `fan`.
// The tangent across the boundary at a boundary vertex v of m >= 2 faces, with edge
// neighbours e_0 .. e_m (e_0, e_m on the boundary) and, for quads, far corners d_0 .. d_m-1:
// the left eigenvector, for its largest eigenvalue across the boundary, of the step's matrix
// on that ring (which the ring's own rules close: v' = (e_0 + 6v + e_m) / 8, the boundary
// edges' midpoints, the interior edges' and faces' points). Interior weights a_k = sin(k th),
// th = pi / m, and for quads b_k = B (sin(k th) + sin((k + 1) th)); the eigenvalue and the
// weights of v and e_0 = e_m follow from the columns of v, e_0 and the interior (derived for
// these plain rules: Biermann et al.'s and Hoppe et al.'s masks belong to modified rules,
// which give other cross tangents where m is not the regular 2 (quads) or 3 (triangles)).
template <class E, class D>
Vec3 boundary_cross_tangent(SubdivisionScheme scheme, uint32_t m, const Vec3& p, const E& e, const D& d) {
    const double th = kPi / m, c = std::cos(th), s = std::sin(th), S = c / s + 1 / s;  // S = sum sin(k th), k < m
    const bool quads = scheme == SubdivisionScheme::CatmullClark;
    // Loop: e_k' = (3 v + 3 e_k + e_k-1 + e_k+1) / 8, so lambda = 3/8 + cos(th) / 4.
    // Catmull-Clark: e_k' = (6 v + 6 e_k + e_k-1 + e_k+1 + d_k-1 + d_k) / 16 and d_k' the
    // face's mean, so with mu = lambda - 1/4: 32 mu^2 - 4 (1 + c) mu - (1 + c) = 0, B = 1 / (16 mu).
    const double mu = ((1 + c) + std::sqrt((1 + c) * (9 + c))) / 16, B = quads ? 1 / (16 * mu) : 0;
    const double lambda = quads ? 0.25 + mu : 0.375 + 0.25 * c;
    // Column e_0: l_v / 8 + l_0 / 2 + X = lambda l_0; column v: (3/4 - lambda) l_v + l_0 + Y = 0.
    const double X = quads ? s / 16 + B * s / 4 : s / 8, Y = quads ? (0.375 + B / 2) * S : 0.375 * S;
    double lv, l0;
    if (std::fabs(lambda - 0.5) < 1e-12) {  // the regular boundary: lambda = 1/2 as along it
        lv = -8 * X;
        l0 = -Y - 0.25 * lv;
    } else {
        lv = (-Y - X / (lambda - 0.5)) / ((0.75 - lambda) + 1 / (8 * (lambda - 0.5)));
        l0 = (lv / 8 + X) / (lambda - 0.5);
    }
    Vec3 t = p * lv + (e(0) + e(m)) * l0;
    for (uint32_t k = 1; k < m; ++k) t += e(k) * std::sin(k * th);
    if (quads)
        for (uint32_t k = 0; k < m; ++k) t += d(k) * (B * (std::sin(k * th) + std::sin((k + 1) * th)));
    return t;
}

void limit_point(const Level& L, SubdivisionScheme scheme, const Fan& fan, uint32_t v, Vec3& pos, Vec3& normal) {
    const Topology& t = L.t;
    const Vec3 p = L.p[v];
    const uint32_t m = (uint32_t)fan.corners.size();
    auto e = [&](uint32_t k) {  // the k-th edge's far end; on a boundary edge m is the trailing one
        return k < m ? L.p[t.vert[t.next(fan.corners[k])]] : L.p[t.vert[t.prev(fan.corners[m - 1])]];
    };
    auto d = [&](uint32_t k) { return L.p[t.vert[t.next(t.next(fan.corners[k]))]]; };  // a quad's far corner
    Vec3 t1, t2;
    if (fan.boundary) {
        const Vec3 e0 = e(0), em = e(m);
        pos = (e0 + p * 4.0 + em) / 6.0;
        t1 = e0 - em;
        if (m == 1) {  // a corner: it stays, its two boundary curves leave it along its edges
            pos = p;
            t1 = e0 - p;
            t2 = em - p;
        } else {
            t2 = boundary_cross_tangent(scheme, m, p, e, d);
        }
    } else if (scheme == SubdivisionScheme::CatmullClark) {
        const double n = m, th = 2 * kPi / n;
        Vec3 se, sd;
        for (uint32_t k = 0; k < m; ++k) {
            se += e(k);
            sd += d(k);
        }
        pos = (p * (n * n) + se * 4.0 + sd) / (n * (n + 5));
        const double A = 1 + std::cos(th) + std::cos(th / 2) * std::sqrt(2 * (9 + std::cos(th)));
        for (uint32_t k = 0; k < m; ++k) {
            t1 += e(k) * (A * std::cos(k * th)) + d(k) * (std::cos(k * th) + std::cos((k + 1) * th));
            t2 += e(k) * (A * std::sin(k * th)) + d(k) * (std::sin(k * th) + std::sin((k + 1) * th));
        }
    } else {
        const double n = m, th = 2 * kPi / n, a = 0.375 + 0.25 * std::cos(th), beta = (0.625 - a * a) / n;
        const double chi = 1 / (n + 3 / (8 * beta));
        Vec3 se;
        for (uint32_t k = 0; k < m; ++k) {
            se += e(k);
            t1 += e(k) * std::cos(k * th);
            t2 += e(k) * std::sin(k * th);
        }
        pos = p * (1 - n * chi) + se * chi;
    }
    normal = cross(t1, t2);
    const double len = std::sqrt(dot(normal, normal));
    if (len > 1e-9 * std::sqrt(dot(t1, t1) * dot(t2, t2)) && std::isfinite(len)) {
        normal = normal / len;
        return;
    }
    // A degenerate ring (a flat spike, a valence-2 vertex): the faces' own normals.
    Vec3 sum;
    for (uint32_t k = 0; k < m; ++k) sum += cross(e(k) - p, e(fan.boundary ? k + 1 : (k + 1) % m) - p);
    normal = normalize(sum);
    if (!(dot(normal, normal) > 0.5)) normal = {0, 0, 1};
}

}  // namespace rt::subdiv
