// The Lua DAG's store (lua_store.h) as Python reads it: one node at a time for messages
// and CSG operands, and the walk of gr.render, which turns every path from the root to a
// geometry node into one instance (raytracer/scene/flatten.py composes their matrices).
//
// The walk puts the nodes in topological order (the reverse of a depth-first post-order,
// children in the order added), reports a cycle at the add_child that closed it, counts
// the paths into each node first (a scene that expands too far is refused before anything
// is allocated), and gives every instance its node and the matrix of the path into it, in
// the order its parents reached it: the order the core numbers primitives in. The matrix
// products are summed in a fixed order with no fused multiply-add (the build has
// -ffp-contract=off), so they have the same bits on every machine.
#include <algorithm>
#include <cstring>
#include <limits>

#include "bindings/convert.h"
#include "bindings/lua_store.h"

namespace rt::bind {

void install_lua_store(std::uintptr_t state, const std::string& library, std::shared_ptr<LuaStore> s,
                       const std::string& global);

namespace {
constexpr int64_t kChunk = 4294967296LL;
const double kIdentity[12] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0};
}  // namespace

// c = a * b for 3x4 affine matrices (an implicit last row 0 0 0 1), each entry's terms
// summed left to right: the arithmetic dag.lua's mul always had.
void mul(const double* a, const double* b, double* c) {
    for (int i = 0; i < 3; ++i) {
        double a0 = a[i * 4], a1 = a[i * 4 + 1], a2 = a[i * 4 + 2], a3 = a[i * 4 + 3];
        for (int j = 0; j < 3; ++j) c[i * 4 + j] = a0 * b[j] + a1 * b[4 + j] + a2 * b[8 + j] + a3 * 0.0;
        c[i * 4 + 3] = a0 * b[3] + a1 * b[7] + a2 * b[11] + a3;
    }
}

size_t LuaStore::bytes() const {
    return kind.capacity() * 21 + names.capacity() + name_end.capacity() * 8 + (ms.capacity() + places.capacity()) * 8 +
           edges.capacity() * sizeof(Edge);
}

int32_t LuaStore::add(int8_t k, const char* name, size_t len, int64_t where, int32_t aux_value) {
    if (kind.size() >= size_t(std::numeric_limits<int32_t>::max())) throw std::bad_alloc();
    names.append(name, len);
    name_end.push_back(names.size());
    kind.push_back(k);
    mat.push_back(-1);
    xf.push_back(0);
    aux.push_back(aux_value);
    wh.push_back(where);
    return int32_t(kind.size());
}

int32_t LuaStore::block(const double* m) {
    ms.insert(ms.end(), m, m + 12);
    return int32_t(ms.size() / 12);
}

int64_t LuaStore::encode(const std::string& source, long long line) {
    auto it = source_index.find(source);
    int64_t k;
    if (it != source_index.end()) {
        k = it->second;
    } else {
        sources.push_back(source);
        k = int64_t(sources.size());
        source_index.emplace(source, k);
    }
    return line < 0 ? k * kChunk + (-line) * 2 + 1 : k * kChunk + line * 2;
}

std::pair<std::string, long long> LuaStore::decode(int64_t where) const {
    int64_t k = where / kChunk, rest = where % kChunk;
    long long line = rest / 2;
    if (rest % 2 == 1) line = -line;
    return {k >= 1 && size_t(k) <= sources.size() ? sources[k - 1] : std::string("?"), line};
}

void LuaStore::index_children() {
    if (indexed_edges == edges.size() && start.size() == count() + 1) return;
    start.assign(count() + 1, 0);
    for (const Edge& e : edges) ++start[e.parent];
    for (size_t i = 1; i < start.size(); ++i) start[i] += start[i - 1];
    slot.assign(edges.size(), 0);
    std::vector<uint32_t> fill(start.begin(), start.end() - 1);
    for (size_t k = 0; k < edges.size(); ++k) slot[fill[edges[k].parent - 1]++] = uint32_t(k);
    indexed_edges = edges.size();
}

namespace {

py::bytes bytes_of(const std::string& text) { return py::bytes(text); }

template <class T>
py::array_t<T> array_of(const std::vector<T>& v, py::ssize_t cols = 1) {
    py::array_t<T> a(cols == 1 ? std::vector<py::ssize_t>{py::ssize_t(v.size())}
                               : std::vector<py::ssize_t>{py::ssize_t(v.size()) / cols, cols});
    if (!v.empty()) std::memcpy(a.mutable_data(), v.data(), v.size() * sizeof(T));
    return a;
}

struct Walk {
    LuaStore& s;
    std::vector<double> W;  // path matrices, 12 each; ref r (1-based) at (r - 1) * 12
    std::vector<int32_t> leaf_n, leaf_o, leaf_c;

    const double* matrix(int32_t b) const { return b == 0 ? kIdentity : &s.ms[size_t(b - 1) * 12]; }
    const double* path(int32_t ref) const { return ref == 0 ? kIdentity : &W[size_t(ref - 1) * 12]; }
    int32_t store(const double* m) {
        W.insert(W.end(), m, m + 12);
        return int32_t(W.size() / 12);
    }
    // The matrix a node gives its children, composed with path `ref`: a new ref.
    int32_t compose(int32_t ref, int32_t pose, int32_t own) {
        double here[12], out[12];
        if (pose)
            mul(matrix(pose), matrix(own), here);
        else
            std::memcpy(here, matrix(own), sizeof here);
        if (ref == 0) return store(here);
        mul(path(ref), here, out);
        return store(out);
    }
    // The refs one path (o, c) into node id gives its children (close -1: static).
    std::pair<int32_t, int32_t> child_refs(int32_t id, int32_t o, int32_t c, bool moving) {
        int32_t own = s.xf[id - 1];
        auto p = s.pose.find(id);
        int32_t pose = p == s.pose.end() ? 0 : p->second;
        int32_t co = o;
        if (pose || own != 0) co = compose(o, pose, own);
        if (!moving) return {co, -1};
        int32_t pc = c != -1 ? c : o;
        auto xc = s.xc.find(id);
        if (xc != s.xc.end()) return {co, compose(pc, pose, xc->second)};
        if (pose || own != 0) return {co, compose(pc, pose, own)};
        return {co, pc};
    }
    void leaf(int32_t id, int32_t o, int32_t c, bool moving) {
        leaf_n.push_back(id);
        leaf_o.push_back(o);
        leaf_c.push_back(moving ? (c != -1 ? c : o) : -1);
    }
};

py::tuple walk(LuaStore& s, int32_t root, int64_t max_instances) {
    s.index_children();
    size_t n = s.count();
    s.reached.resize(n + 1, 0);
    // Post-order, iteratively. pos[id]: 0 unseen, -1 on the DFS path, else its position.
    std::vector<int64_t> pos(n + 1, 0);
    std::vector<int32_t> order, path;
    struct Frame {
        int32_t id;
        uint32_t i;
        int64_t at;  // where of the add_child that reached it (-1: the root)
    };
    std::vector<Frame> stack{{root, 0, -1}};
    while (!stack.empty()) {
        Frame f = stack.back();
        stack.pop_back();
        bool fresh = true;
        if (f.i == 0) {
            if (pos[f.id] > 0) {
                fresh = false;
            } else if (pos[f.id] == -1) {
                auto from = std::find(path.begin(), path.end(), f.id);
                py::list ids;
                for (auto it = from; it != path.end(); ++it) ids.append(*it);
                return py::make_tuple("cycle", f.at >= 0 ? f.at : s.wh[f.id - 1], ids);
            } else {
                pos[f.id] = -1;
                s.reached[f.id] = 1;
                path.push_back(f.id);
            }
        }
        if (!fresh) continue;
        uint32_t first = s.start[f.id - 1], count = s.start[f.id] - first;
        if (f.i < count) {
            const LuaStore::Edge& e = s.edges[s.slot[first + f.i]];
            stack.push_back({f.id, f.i + 1, f.at});
            stack.push_back({e.child, 0, e.wh});
        } else {
            path.pop_back();
            order.push_back(f.id);
            pos[f.id] = int64_t(order.size());
        }
    }
    // Everything below a reached CSG solid's operands is reached too (lua/reach.py).
    std::vector<int32_t> todo;
    for (int32_t id : order) {
        auto o = s.ops.find(id);
        if (o != s.ops.end()) todo.insert(todo.end(), {o->second.first, o->second.second});
    }
    std::vector<uint8_t> seen(n + 1, 0);
    while (!todo.empty()) {
        int32_t id = todo.back();
        todo.pop_back();
        if (seen[id]) continue;
        seen[id] = s.reached[id] = 1;
        for (uint32_t k = s.start[id - 1]; k < s.start[id]; ++k) todo.push_back(s.edges[s.slot[k]].child);
        auto o = s.ops.find(id);
        if (o != s.ops.end()) todo.insert(todo.end(), {o->second.first, o->second.second});
    }
    // Paths into each node (by position), counted before anything is allocated.
    size_t no = order.size();
    std::vector<int64_t> count(no + 1, 0);
    count[no] = 1;
    int64_t total = 0;
    for (size_t k = no; k >= 1; --k) {
        int32_t id = order[k - 1];
        int64_t c = count[k];
        if (s.is_geometry(id)) {
            total += c;
            if (total > max_instances) return py::make_tuple("instances");
        }
        for (uint32_t j = s.start[id - 1]; j < s.start[id]; ++j) {
            int64_t& into = count[pos[s.edges[s.slot[j]].child]];
            into = std::min<int64_t>(into + c, max_instances + 1);
        }
    }
    // The refs into each position: the first inline, any more in a list of their own.
    Walk w{s, {}, {}, {}, {}};
    w.leaf_n.reserve(total);
    w.leaf_o.reserve(total);
    w.leaf_c.reserve(total);
    constexpr int32_t kNone = std::numeric_limits<int32_t>::min();
    std::vector<int32_t> in_o(no + 1, kNone), in_c(no + 1, -1), more(no + 1, -1);
    std::vector<std::vector<std::pair<int32_t, int32_t>>> lists;
    auto append = [&](int64_t p, int32_t o, int32_t c) {
        if (in_o[p] == kNone) {
            in_o[p] = o;
            in_c[p] = c;
            return;
        }
        if (more[p] < 0) {
            more[p] = int32_t(lists.size());
            lists.push_back({{in_o[p], in_c[p]}});
        }
        lists[more[p]].push_back({o, c});
    };
    in_o[no] = 0;
    for (size_t k = no; k >= 1; --k) {
        int32_t id = order[k - 1];
        bool geometry = s.is_geometry(id);
        uint32_t c0 = s.start[id - 1], c1 = s.start[id];
        bool has_xc = s.xc.count(id) > 0;
        if (more[k] < 0) {  // one path: the common case
            int32_t o = in_o[k], c = in_c[k];
            bool moving = c != -1 || has_xc;
            if (geometry) w.leaf(id, o, c, moving);
            if (c1 > c0) {
                auto [co, cc] = w.child_refs(id, o, c, moving);
                for (uint32_t j = c0; j < c1; ++j) append(pos[s.edges[s.slot[j]].child], co, cc);
            }
        } else {
            std::vector<std::pair<int32_t, int32_t>> refs = std::move(lists[more[k]]);
            bool moving = has_xc;
            for (auto& r : refs) moving = moving || r.second != -1;
            if (geometry)
                for (auto& r : refs) w.leaf(id, r.first, r.second, moving);
            if (c1 > c0) {
                std::vector<std::pair<int32_t, int32_t>> child;
                for (auto& r : refs) child.push_back(w.child_refs(id, r.first, r.second, moving));
                for (uint32_t j = c0; j < c1; ++j) {
                    int64_t p = pos[s.edges[s.slot[j]].child];
                    for (auto& r : child) append(p, r.first, r.second);
                }
            }
        }
    }
    return py::make_tuple("ok", array_of(w.leaf_n), array_of(w.leaf_o), array_of(w.leaf_c), array_of(w.W, 12));
}

// scene/flatten.py's world matrices: path (ref 0: identity) * (node matrix * placement),
// in chunks of `chunk` leaves as flatten.py has always composed them: in a chunk where
// some leaf is an nh primitive, every leaf's node matrix is multiplied by its placement
// (the identity for the others), else taken as it is. (The two differ only in the sign
// of a zero; the bits stay those of every earlier rt.)
py::array_t<double> compose(LuaStore& s, const Array<int32_t>& nodes, const Array<int32_t>& refs,
                            const Array<double>& paths, bool close, int sphere, int box, size_t chunk) {
    size_t n = (size_t)nodes.size();
    if ((size_t)refs.size() != n) throw py::value_error("nodes and refs differ in length");
    size_t npaths = paths.ndim() == 2 && paths.shape(1) == 12 ? (size_t)paths.shape(0) : 0;
    py::array_t<double> out({(py::ssize_t)n, (py::ssize_t)12});
    double* o = out.mutable_data();
    const int32_t* nd = nodes.data();
    const int32_t* rf = refs.data();
    auto placed = [&](int32_t node) {
        int k = s.kind[node];
        return (k == sphere || k == box) && s.aux[node] > 0;
    };
    for (size_t c0 = 0; c0 < n; c0 += chunk) {
        size_t c1 = std::min(n, c0 + chunk);
        bool any = false;
        for (size_t i = c0; i < c1 && !any; ++i) {
            if (nd[i] < 0 || (size_t)nd[i] >= s.count()) throw py::value_error("node out of range");
            any = placed(nd[i]);
        }
        for (size_t i = c0; i < c1; ++i) {
            int32_t node = nd[i];
            if (node < 0 || (size_t)node >= s.count()) throw py::value_error("node out of range");
            int32_t b = s.xf[node];
            if (close) {
                auto x = s.xc.find(node + 1);
                if (x != s.xc.end() && x->second > 0) b = x->second;
            }
            const double* m = b == 0 ? kIdentity : &s.ms[size_t(b - 1) * 12];
            double loc[12];
            if (!any) {
                std::memcpy(loc, m, sizeof loc);
            } else {
                double obj[12];
                std::memcpy(obj, kIdentity, sizeof obj);
                if (placed(node)) {
                    const double* p = &s.places[size_t(s.aux[node] - 1) * 4];
                    obj[0] = obj[5] = obj[10] = p[3];
                    obj[3] = p[0] + 0.0;
                    obj[7] = p[1] + 0.0;
                    obj[11] = p[2] + 0.0;
                }
                if (b > 0)
                    mul(m, obj, loc);
                else
                    std::memcpy(loc, obj, sizeof loc);
            }
            int32_t r = rf[i];
            if (r > 0) {
                if ((size_t)r > npaths) throw py::value_error("path ref out of range");
                mul(paths.data() + size_t(r - 1) * 12, loc, o + i * 12);
            } else {
                std::memcpy(o + i * 12, loc, sizeof loc);
            }
        }
    }
    return out;
}

}  // namespace

void bind_lua_store(py::module_& m) {
    py::class_<LuaStore, std::shared_ptr<LuaStore>>(
        m, "LuaStore", "The scene DAG a Lua script builds (raytracer/lua/dag.lua), stored in C++")
        .def(py::init([](int mesh_code, int csg_code, size_t limit) {
                 auto s = std::make_shared<LuaStore>();
                 s->mesh_code = int8_t(mesh_code);
                 s->csg_code = int8_t(csg_code);
                 s->limit = limit;
                 return s;
             }),
             py::arg("mesh_code"), py::arg("csg_code"), py::arg("limit"))
        .def(
            "install",
            [](std::shared_ptr<LuaStore> s, std::uintptr_t state, const std::string& library,
               const std::string& global) { install_lua_store(state, library, std::move(s), global); },
            py::arg("state"), py::arg("library"), py::arg("global_name"),
            "Registers the store's C functions into the Lua state at `state` (lupa's library "
            "file `library`) as a table in the global `global_name`; the state shares the store.")
        .def("count", &LuaStore::count)
        .def("info",
             [](LuaStore& s, int32_t id) {
                 auto [src, line] = s.decode(s.wh[id - 1]);
                 auto xc = s.xc.find(id);
                 auto pose = s.pose.find(id);
                 return py::make_tuple(int(s.kind[id - 1]), bytes_of(s.name(id)), bytes_of(src), line, s.mat[id - 1],
                                       s.aux[id - 1], s.xf[id - 1], xc == s.xc.end() ? 0 : xc->second,
                                       s.surf.count(id) > 0, pose == s.pose.end() ? 0 : pose->second);
             })
        .def("matrix",
             [](LuaStore& s, int32_t b) {
                 py::tuple t(12);
                 for (int i = 0; i < 12; ++i) t[i] = b == 0 ? kIdentity[i] : s.ms[size_t(b - 1) * 12 + i];
                 return t;
             })
        .def("place",
             [](LuaStore& s, int32_t k) {
                 const double* p = &s.places[size_t(k - 1) * 4];
                 return py::make_tuple(p[0], p[1], p[2], p[3]);
             })
        .def("children",
             [](LuaStore& s, int32_t id) {
                 s.index_children();
                 py::list out;
                 for (uint32_t k = s.start[id - 1]; k < s.start[id]; ++k) {
                     const LuaStore::Edge& e = s.edges[s.slot[k]];
                     auto [src, line] = s.decode(e.wh);
                     out.append(py::make_tuple(e.child, bytes_of(src), line));
                 }
                 return out;
             })
        .def("decode",
             [](LuaStore& s, int64_t where) {
                 auto [src, line] = s.decode(where);
                 return py::make_tuple(bytes_of(src), line);
             })
        .def("compose", &compose, py::arg("nodes"), py::arg("refs"), py::arg("paths"), py::arg("close"),
             py::arg("sphere"), py::arg("box"), py::arg("chunk"),
             "(N, 12) world matrices of leaves (0-based node ids) and their path refs")
        .def("walk", &walk, py::arg("root"), py::arg("max_instances"),
             "('cycle', where, ids) | ('instances',) | ('ok', nodes, open refs, close refs, paths (K, 12))")
        .def("arrays",
             [](LuaStore& s) {
                 std::vector<int32_t> kind(s.kind.begin(), s.kind.end()), xc_ids, xc_blocks;
                 for (auto& [id, b] : s.xc) {
                     xc_ids.push_back(id);
                     xc_blocks.push_back(b);
                 }
                 std::vector<int32_t> surf(s.surf.begin(), s.surf.end());
                 std::sort(surf.begin(), surf.end());
                 return py::make_tuple(array_of(kind), array_of(s.mat), array_of(s.xf), array_of(s.aux), array_of(s.ms),
                                       array_of(s.places), array_of(xc_ids), array_of(xc_blocks), array_of(surf));
             })
        .def(
            "set_closes",
            [](LuaStore& s, const Array<int32_t>& ids, const Array<int32_t>& blocks) {
                if (ids.size() != blocks.size()) throw py::value_error("ids and blocks differ in length");
                for (py::ssize_t i = 0; i < ids.size(); ++i) {
                    int32_t id = ids.data()[i], b = blocks.data()[i];
                    if (id < 1 || (size_t)id > s.count() || b < 0 || (size_t)b * 12 > s.ms.size())
                        throw py::value_error("no such node or block");
                    if (b == 0)
                        s.xc.erase(id);
                    else
                        s.xc[id] = b;
                }
            },
            py::arg("ids"), py::arg("blocks"),
            "Sets nodes' close matrices to these blocks (0: none): scene/keyframe_steps.py's steps")
        .def(
            "add_blocks",
            [](LuaStore& s, const Array<double>& m) {
                if (m.ndim() != 2 || m.shape(1) != 12) throw py::value_error("matrices must have shape (K, 12)");
                std::vector<int32_t> out;
                for (py::ssize_t i = 0; i < m.shape(0); ++i) out.push_back(s.block(m.data() + i * 12));
                return array_of(out);
            },
            py::arg("matrices"), "New matrix blocks (K, 12): their numbers")
        .def("unreached", [](LuaStore& s) {
            s.reached.resize(s.count() + 1, 0);
            int64_t n = 0, first = 0;
            for (size_t id = 1; id <= s.count(); ++id) {
                if (s.is_geometry(int32_t(id)) && !s.reached[id] && !s.operand.count(int32_t(id))) {
                    ++n;
                    if (!first) first = int64_t(id);
                }
            }
            return py::make_tuple(n, first);
        });
}

}  // namespace rt::bind
