// The scene DAG of a Lua script (raytracer/lua/dag.lua), stored in C++: a node is an index
// into compact arrays, its handle in the script a small userdata holding that index.
//
// Lua calls the store through C functions registered into lupa's state (lua_store.cpp);
// Python reads it directly (info, children, the flatten walk: lua_walk.cpp). One store a
// script run, shared by the Lua state and Python (whichever lets go last frees it).
#pragma once

#include <cstdint>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <utility>
#include <vector>

namespace rt::bind {

struct LuaStore {
    // Per node (index id - 1): shape code (node and joint below the lowest geometry code),
    // material id (-1: none), matrix block (0: identity), aux (nh primitives: place index,
    // 1-based, 0 none; Python shapes: their data's id), where (encoded), and name.
    std::vector<int8_t> kind;
    std::vector<int32_t> mat, xf, aux;
    std::vector<int64_t> wh;
    std::string names;
    std::vector<uint64_t> name_end;
    // Matrix blocks (12 numbers each, 3x4 row-major; block b at (b - 1) * 12) and placements
    // (x, y, z, size each).
    std::vector<double> ms, places;
    // The edges, in the order add_child made them: parent, child, where.
    struct Edge {
        int32_t parent, child;
        int64_t wh;
    };
    std::vector<Edge> edges;
    // Sparse: close matrix, joint pose, surfaced, a CSG node's operands, being one.
    std::unordered_map<int32_t, int32_t> xc, pose;
    std::unordered_set<int32_t> surf, operand;
    std::unordered_map<int32_t, std::pair<int32_t, int32_t>> ops;
    // Reached by a render's walk (or below a reached CSG solid's operands).
    std::vector<uint8_t> reached;
    // Chunk names of where codes: code = chunk * 2^32 + |line| * 2 + (tail call ? 1 : 0).
    std::vector<std::string> sources;
    std::unordered_map<std::string, int64_t> source_index;
    int8_t mesh_code = -1, csg_code = 0;  // the lowest geometry code, CSG's
    size_t limit = size_t(4) << 30;       // bytes the store may use (the script's memory limit)

    size_t count() const { return kind.size(); }
    size_t bytes() const;
    bool is_geometry(int32_t id) const { return kind[id - 1] >= mesh_code; }
    std::string name(int32_t id) const {
        uint64_t a = id > 1 ? name_end[id - 2] : 0;
        return names.substr(a, name_end[id - 1] - a);
    }
    int32_t add(int8_t k, const char* name, size_t len, int64_t where, int32_t aux_value);
    int32_t block(const double* m);
    int64_t encode(const std::string& source, long long line);
    std::pair<std::string, long long> decode(int64_t where) const;

    // The metatables of handles (kept in the Lua registry under these keys) and where the
    // last chunk looked up was (a cache of `sources`).
    const void* node_mt = nullptr;
    const void* geometry_mt = nullptr;
    const char* last_source = nullptr;
    int64_t last_chunk = 0;

    // Children of every node in the order added (CSR over `edges`): node id's are the edges
    // slot[start[id - 1] .. start[id]). Rebuilt when edges were added since.
    void index_children();
    std::vector<uint32_t> start, slot;
    size_t indexed_edges = size_t(-1);
};

// c = a * b for 3x4 affine matrices (lua_walk.cpp): the arithmetic of dag.lua's mul.
void mul(const double* a, const double* b, double* c);

}  // namespace rt::bind
