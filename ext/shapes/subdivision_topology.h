// The connectivity and refinement steps of subdivision (shapes/subdivision.h), shared by
// subdivision.cpp (the control mesh, the result) and subdivision_steps.cpp (the rules and
// the limit masks). A face is a run of corners, a corner's out half-edge runs from its vertex
// to the next corner's, and its twin is the corner whose half-edge runs back (none on a
// boundary). The next level's twins follow from the old ones without any search, so a level
// costs one pass over its corners.
#pragma once
#include <cstdint>
#include <vector>

#include "math.h"
#include "shapes/subdivision.h"

namespace rt::subdiv {

constexpr uint32_t kNone = 0xffffffffu;
constexpr double kPi = 3.14159265358979323846;

// One level's connectivity.
struct Topology {
    uint32_t size = 0;                  // corners a face when all faces have as many (levels >= 1), else 0
    std::vector<uint32_t> first;        // size 0: face f's corners are first[f] .. first[f + 1] - 1
    std::vector<uint32_t> face_of;      // size 0: each corner's face
    std::vector<uint32_t> vert;         // corner -> vertex
    std::vector<uint32_t> twin;         // corner -> the corner whose half-edge runs back, or kNone
    std::vector<uint32_t> edge;         // corner -> the edge of its out half-edge
    std::vector<uint32_t> edge_corner;  // edge -> its first corner
    uint32_t faces = 0;

    uint32_t face(uint32_t c) const { return size ? c / size : face_of[c]; }
    uint32_t begin(uint32_t f) const { return size ? f * size : first[f]; }
    uint32_t end(uint32_t f) const { return size ? (f + 1) * size : first[f + 1]; }
    uint32_t next(uint32_t c) const { return c + 1 == end(face(c)) ? begin(face(c)) : c + 1; }
    uint32_t prev(uint32_t c) const { return c == begin(face(c)) ? end(face(c)) - 1 : c - 1; }
    uint32_t edges() const { return (uint32_t)edge_corner.size(); }

    // Numbers the edges from the twins, in corner order (each edge at its first corner).
    void number_edges() {
        edge.assign(vert.size(), kNone);
        edge_corner.clear();
        for (uint32_t c = 0; c < (uint32_t)vert.size(); ++c) {
            if (twin[c] != kNone && twin[c] < c) {
                edge[c] = edge[twin[c]];
            } else {
                edge[c] = (uint32_t)edge_corner.size();
                edge_corner.push_back(c);
            }
        }
    }
};

// The corners around a vertex counter-clockwise (seen from the side the faces wind
// counter-clockwise on): each corner's out half-edge, then its face, then the next corner's.
// On a boundary the fan starts at the corner whose out half-edge is a boundary edge.
struct Fan {
    std::vector<uint32_t> corners;
    bool boundary = false;
};

// The fan of the vertex at corner c0, which has `count` corners in all; fewer in the fan
// means faces meet at the vertex without sharing edges around it.
inline void fan_of(const Topology& t, uint32_t c0, uint32_t count, Fan& fan) {
    uint32_t c = c0;
    fan.boundary = false;
    for (uint32_t i = 0; i < count; ++i) {  // clockwise to a boundary, if there is one
        if (t.twin[c] == kNone) {
            fan.boundary = true;
            break;
        }
        uint32_t n = t.next(t.twin[c]);
        if (n == c0) break;
        c = n;
    }
    if (!fan.boundary) c = c0;
    const uint32_t start = c;
    fan.corners.clear();
    for (uint32_t i = 0; i < count; ++i) {
        fan.corners.push_back(c);
        uint32_t p = t.twin[t.prev(c)];
        if (p == kNone || p == start) break;
        c = p;
    }
}

struct Level {
    Topology t;
    std::vector<Vec3> p;           // vertex positions
    std::vector<double> uv;        // 2 a corner, when the file has vt
    std::vector<uint8_t> face_uv;  // whether each face has them
};

// One refinement step of each scheme (the level's positions, connectivity and (u, v)).
Level catmull_clark_step(const Level& L);
Level loop_step(const Level& L);
// The limit position and unit normal of vertex v, whose fan (at the last level) is `fan`.
void limit_point(const Level& L, SubdivisionScheme scheme, const Fan& fan, uint32_t v, Vec3& pos, Vec3& normal);

}  // namespace rt::subdiv
