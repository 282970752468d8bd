// Catmull-Clark and Loop subdivision with limit positions and limit normals
// (shapes/subdivision.h): the control mesh's connectivity and checks, the levels, the result.
#include "shapes/subdivision.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "shapes/subdivision_topology.h"

namespace rt {

const std::vector<SubdivisionSchemeInfo>& subdivision_schemes() {
    static const std::vector<SubdivisionSchemeInfo> s = {
        {"catmull-clark", SubdivisionScheme::CatmullClark, "Catmull-Clark: faces of any size, quads after one level"},
        {"loop", SubdivisionScheme::Loop, "Loop: triangles only"}};
    return s;
}

using namespace subdiv;

namespace {

std::string vtx(uint32_t v) { return "vertex " + std::to_string((uint64_t)v + 1); }

Level control_level(const Mesh& m, SubdivisionScheme scheme) {
    if (m.polygon_sizes.empty()) throw std::logic_error("subdivide: the mesh was not parsed with its polygons");
    Level L;
    Topology& t = L.t;
    const size_t nf = m.polygon_sizes.size();
    auto line_of = [&](uint32_t f) { return m.polygon_lines.empty() ? 0L : (long)m.polygon_lines[f]; };
    auto fail = [&](uint32_t f, const std::string& what) { throw ObjError(m.path, line_of(f), what); };
    const bool uv = !m.texcoord_index.empty();
    t.faces = (uint32_t)nf;
    t.first.reserve(nf + 1);
    size_t tri = 0;
    for (uint32_t f = 0; f < nf; ++f) {
        const uint32_t k = m.polygon_sizes[f];
        if (scheme == SubdivisionScheme::Loop && k != 3)
            fail(f, "subdivide = 'loop' needs triangles, and this face has " + std::to_string(k) +
                        " corners ('catmull-clark' takes faces of any size)");
        t.first.push_back((uint32_t)t.vert.size());
        const uint32_t* T = &m.triangles[3 * tri];
        // Corner j of the fan-triangulated face: the first triangle's corner 0, then corner 1
        // of each triangle, then the last triangle's corner 2.
        auto corner = [&](uint32_t j) -> size_t { return j == 0 ? 0 : j + 1 < k ? 3 * (j - 1) + 1 : 3 * (k - 3) + 2; };
        for (uint32_t j = 0; j < k; ++j) {
            t.vert.push_back(T[corner(j)]);
            t.face_of.push_back(f);
            if (uv) {
                uint32_t ti = m.texcoord_index[3 * tri + corner(j)];
                L.uv.push_back(ti == kNoIndex ? 0.0 : m.texcoords[2 * ti]);
                L.uv.push_back(ti == kNoIndex ? 0.0 : m.texcoords[2 * ti + 1]);
            }
        }
        if (uv) L.face_uv.push_back(m.texcoord_index[3 * tri] != kNoIndex);
        std::vector<uint32_t> sorted(t.vert.end() - k, t.vert.end());
        std::sort(sorted.begin(), sorted.end());
        auto twice = std::adjacent_find(sorted.begin(), sorted.end());
        if (twice != sorted.end())
            fail(f, "this face uses " + vtx(*twice) + " twice; subdivision needs distinct corners");
        tri += k - 2;
    }
    t.first.push_back((uint32_t)t.vert.size());
    const uint32_t nc = (uint32_t)t.vert.size();

    // Twins: the half-edges sorted by their vertex pair.
    std::vector<std::pair<uint64_t, uint32_t>> keys(nc);
    for (uint32_t c = 0; c < nc; ++c) {
        uint64_t a = t.vert[c], b = t.vert[t.next(c)];
        keys[c] = {std::min(a, b) << 32 | std::max(a, b), c};
    }
    std::sort(keys.begin(), keys.end());
    t.twin.assign(nc, kNone);
    for (size_t i = 0, j; i < nc; i = j) {
        for (j = i + 1; j < nc && keys[j].first == keys[i].first; ++j) {}
        const uint32_t c1 = keys[i].second, a = t.vert[c1], b = t.vert[t.next(c1)];
        const std::string edge = "the edge from " + vtx(std::min(a, b)) + " to " + vtx(std::max(a, b));
        if (j - i > 2)
            fail(t.face(keys[i + 2].second), "this face shares " + edge + " with two other faces (lines " +
                                                 std::to_string(line_of(t.face(c1))) + " and " +
                                                 std::to_string(line_of(t.face(keys[i + 1].second))) +
                                                 "); subdivision needs every edge in at most two faces");
        if (j - i == 2) {
            const uint32_t c2 = keys[i + 1].second;
            if (t.vert[c1] == t.vert[c2])
                fail(t.face(c2), "this face runs along " + edge + " the same way as the face on line " +
                                     std::to_string(line_of(t.face(c1))) +
                                     "; subdivision needs neighbouring faces to wind the same way round");
            t.twin[c1] = c2;
            t.twin[c2] = c1;
        }
    }
    t.number_edges();

    // Every vertex's faces must form one fan.
    size_t nv = m.vertex_count();
    std::vector<uint32_t> count(nv, 0), some(nv, kNone);
    for (uint32_t c = 0; c < nc; ++c) {
        if (some[t.vert[c]] == kNone) some[t.vert[c]] = c;
        ++count[t.vert[c]];
    }
    Fan fan;
    for (uint32_t v = 0; v < nv; ++v) {
        if (!count[v]) continue;
        fan_of(t, some[v], count[v], fan);
        if (fan.corners.size() != count[v])
            fail(t.face(some[v]), "this face's " + vtx(v) +
                                      " is a point where faces meet without sharing an edge around it; subdivision "
                                      "needs the faces at each vertex to form one fan");
    }
    L.p.resize(nv);
    for (size_t v = 0; v < nv; ++v) L.p[v] = {m.positions[3 * v], m.positions[3 * v + 1], m.positions[3 * v + 2]};
    return L;
}

}  // namespace

uint64_t subdivided_triangle_count(const Mesh& control, SubdivisionScheme scheme, int level) {
    uint64_t corners = 0;
    for (uint32_t k : control.polygon_sizes) corners += k;
    if (scheme == SubdivisionScheme::Loop) return (uint64_t)control.polygon_sizes.size() << (2 * level);
    return (corners << (2 * (level - 1))) * 2;
}

Mesh subdivide(const Mesh& control, SubdivisionScheme scheme, int level) {
    if (level < kMinSubdivisionLevel || level > kMaxSubdivisionLevel)
        throw std::invalid_argument("subdivision level " + std::to_string(level) + " out of range " +
                                    std::to_string(kMinSubdivisionLevel) + ".." + std::to_string(kMaxSubdivisionLevel));
    Level L = control_level(control, scheme);
    for (int i = 0; i < level; ++i)
        L = scheme == SubdivisionScheme::CatmullClark ? catmull_clark_step(L) : loop_step(L);

    const Topology& t = L.t;
    const size_t nv = L.p.size(), nc = t.vert.size();
    std::vector<uint32_t> count(nv, 0), some(nv, kNone);
    for (uint32_t c = 0; c < (uint32_t)nc; ++c) {
        if (some[t.vert[c]] == kNone) some[t.vert[c]] = c;
        ++count[t.vert[c]];
    }
    Mesh out;
    out.path = control.path;
    out.quick_bvh = true;
    out.positions.resize(3 * nv + 1, 0.0f);  // one float of padding for Embree's 16-byte loads
    out.normals.resize(3 * nv);
    Fan fan;
    for (uint32_t v = 0; v < (uint32_t)nv; ++v) {
        Vec3 pos = L.p[v], n(0, 0, 1);
        if (count[v]) {
            fan_of(t, some[v], count[v], fan);
            limit_point(L, scheme, fan, v, pos, n);
        }
        for (int a = 0; a < 3; ++a) {
            out.positions[3 * v + a] = (float)pos[a];
            out.normals[3 * v + a] = (float)n[a];
        }
        out.bounds.extend({out.positions[3 * v], out.positions[3 * v + 1], out.positions[3 * v + 2]});
    }
    // Catmull-Clark's quads become two triangles each, cut along their first diagonal.
    const bool quads = scheme == SubdivisionScheme::CatmullClark;
    const bool uv = !L.uv.empty();
    out.triangles.reserve(quads ? 6 * (size_t)t.faces : 3 * (size_t)t.faces);
    for (uint32_t f = 0; f < t.faces; ++f) {
        const uint32_t b = t.begin(f);
        const uint32_t cs[2][3] = {{b, b + 1, b + 2}, {b, b + 2, b + 3}};
        for (int k = 0; k < (quads ? 2 : 1); ++k)
            for (uint32_t c : cs[k]) {
                out.triangles.push_back(t.vert[c]);
                if (uv) out.texcoord_index.push_back(L.face_uv[f] ? c : kNoIndex);
            }
    }
    out.normal_index = out.triangles;
    if (uv) out.texcoords.assign(L.uv.begin(), L.uv.end());
    return out;
}

}  // namespace rt
