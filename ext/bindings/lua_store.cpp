// The C functions raytracer/lua/dag.lua builds the DAG with, registered into lupa's Lua
// state (lua_api.h): the quick paths of the common gr calls, in one C call each.
//
// Each quick path checks what dag.lua's Lua checks did and answers a handle (or true) when
// the call is good, nil when a check fails (dag.lua then asks Python, whose message it is),
// and false when the call is good but was not made from a scene file's own function (a C
// function, a load()ed string): dag.lua then finds the line itself and calls again with it.
// Nothing here raises but "not enough memory" (the store's size is the script's to limit).
//
// A handle is a 4-byte userdata holding the node's id, with prelude.lua's node metatable
// (locked by __metatable): a script can neither forge one nor reach its id.
#include <cmath>
#include <cstring>
#include <memory>
#include <new>

#include "bindings/convert.h"
#include "bindings/lua_api.h"
#include "bindings/lua_store.h"

namespace rt::bind {

namespace {

const lua::Api* A = nullptr;
char kNodeMt, kGeometryMt;  // registry keys of the handles' metatables
constexpr int64_t kChunk = 4294967296LL;

LuaStore& store(lua::State* L) { return **static_cast<std::shared_ptr<LuaStore>*>(A->touserdata(L, lua::upvalue(1))); }

int fail_memory(lua::State* L) {
    A->pushlstring(L, "not enough memory", 17);
    return A->error(L);
}

// The node id of a handle at idx, 0 for anything else.
int32_t handle(lua::State* L, LuaStore& s, int idx) {
    if (A->type(L, idx) != lua::kUserdata || !A->getmetatable(L, idx)) return 0;
    const void* mt = A->topointer(L, -1);
    A->settop(L, -2);
    if (mt != s.node_mt && mt != s.geometry_mt) return 0;
    return *static_cast<int32_t*>(A->touserdata(L, idx));
}

// Where the scene code that called the gr function (level 2: above this C function and
// dag.lua's function) is, encoded; false when that frame is not a scene file's.
bool here(lua::State* L, LuaStore& s, int64_t& out) {
    lua::Debug ar;
    if (!A->getstack(L, 2, &ar) || !A->getinfo(L, "Sl", &ar)) return false;
    if (std::strcmp(ar.what, "C") == 0 || ar.source[0] != '@') return false;
    if (ar.source != s.last_source || s.sources[s.last_chunk - 1].size() != ar.srclen ||
        std::memcmp(s.sources[s.last_chunk - 1].data(), ar.source, ar.srclen) != 0) {
        s.last_chunk = s.encode(std::string(ar.source, ar.srclen), 0) / kChunk;
        s.last_source = ar.source;
    }
    out = s.last_chunk * kChunk + int64_t(ar.currentline) * 2;
    return true;
}

// The where argument at idx if given, else here(); false: push false (the caller returns it).
bool where_of(lua::State* L, LuaStore& s, int idx, int64_t& out) {
    if (A->type(L, idx) == lua::kNumber) {
        out = A->tointegerx(L, idx, nullptr);
        return true;
    }
    if (here(L, s, out)) return true;
    A->pushboolean(L, 0);
    return false;
}

bool finite(lua::State* L, int idx, double& v) {
    if (A->type(L, idx) != lua::kNumber) return false;
    v = A->tonumberx(L, idx, nullptr);
    return std::isfinite(v);
}

// A new node and its handle (pushed). False when the store is full.
bool push_node(lua::State* L, LuaStore& s, int8_t kind, int name_idx, int64_t wh, int32_t aux) {
    size_t len = 0;
    const char* name = A->tolstring(L, name_idx, &len);
    if (!name) name = "", len = 0;  // Python's checks make it a string; never trust that here
    int32_t id = 0;
    try {
        if ((s.count() & 0xffff) == 0 && s.bytes() > s.limit) return false;
        id = s.add(kind, name, len, wh, aux);
    } catch (const std::bad_alloc&) {
        return false;
    }
    *static_cast<int32_t*>(A->newuserdatauv(L, sizeof(int32_t), 0)) = id;
    A->rawgetp(L, lua::kRegistryIndex, kind >= s.mesh_code ? &kGeometryMt : &kNodeMt);
    A->setmetatable(L, -2);
    return true;
}

// S.new(kind, name [, where]) -> handle | nil (name not a string) | false
int s_new(lua::State* L) {
    LuaStore& s = store(L);
    if (A->type(L, 2) != lua::kString) {
        A->pushnil(L);
        return 1;
    }
    int64_t wh;
    if (!where_of(L, s, 3, wh)) return 1;
    if (!push_node(L, s, int8_t(A->tointegerx(L, 1, nullptr)), 2, wh, 0)) return fail_memory(L);
    return 1;
}

bool add_place(LuaStore& s, const double* p, int32_t& aux) {
    try {
        s.places.insert(s.places.end(), p, p + 4);
    } catch (const std::bad_alloc&) {
        return false;
    }
    aux = int32_t(s.places.size() / 4);
    return true;
}

// S.placed(kind, name, centre, size [, where]) -> handle | nil | false: gr.nh_box and
// gr.nh_sphere, the call a scene makes millions of. The centre is read as Lua indexes it.
int s_placed(lua::State* L) {
    LuaStore& s = store(L);
    double p[4];
    bool ok = A->type(L, 3) == lua::kTable;
    if (ok) {
        for (int i = 1; i <= 3; ++i) A->geti(L, 3, i);
        ok = finite(L, -3, p[0]) && finite(L, -2, p[1]) && finite(L, -1, p[2]);
        A->settop(L, -4);
    }
    ok = ok && A->type(L, 2) == lua::kString && finite(L, 4, p[3]) && p[3] > 0;
    if (ok) {
        A->pushinteger(L, 3);
        ok = A->next(L, 3) == 0;  // nothing after [3]: exactly the three numbers
        if (!ok) A->settop(L, -3);
    }
    if (!ok) {
        A->pushnil(L);
        return 1;
    }
    int64_t wh;
    if (!where_of(L, s, 5, wh)) return 1;
    int32_t aux;
    if (!add_place(s, p, aux) || !push_node(L, s, int8_t(A->tointegerx(L, 1, nullptr)), 2, wh, aux))
        return fail_memory(L);
    return 1;
}

// S.make(kind, name, where, aux [, x, y, z, size]) -> handle: a node whose checks were
// Python's (with its placement: aux is then the new place).
int s_make(lua::State* L) {
    LuaStore& s = store(L);
    int32_t aux = int32_t(A->tointegerx(L, 4, nullptr));
    if (A->type(L, 5) == lua::kNumber) {
        double p[4];
        for (int i = 0; i < 4; ++i) p[i] = A->tonumberx(L, 5 + i, nullptr);
        if (!add_place(s, p, aux)) return fail_memory(L);
    }
    if (!push_node(L, s, int8_t(A->tointegerx(L, 1, nullptr)), 2, A->tointegerx(L, 3, nullptr), aux))
        return fail_memory(L);
    return 1;
}

// S.id(v) -> the node id of a handle, or nil
int s_id(lua::State* L) {
    int32_t id = handle(L, store(L), 1);
    if (id)
        A->pushinteger(L, id);
    else
        A->pushnil(L);
    return 1;
}

int s_is_geometry(lua::State* L) {
    A->pushboolean(L, store(L).is_geometry(int32_t(A->tointegerx(L, 1, nullptr))));
    return 1;
}

// S.add_child(parent, child [, where]) -> true | nil | false
int s_add_child(lua::State* L) {
    LuaStore& s = store(L);
    int32_t p = handle(L, s, 1), c = handle(L, s, 2);
    if (!p || !c || s.kind[p - 1] == s.csg_code) {
        A->pushnil(L);
        return 1;
    }
    int64_t wh;
    if (!where_of(L, s, 3, wh)) return 1;
    try {
        s.edges.push_back({p, c, wh});
    } catch (const std::bad_alloc&) {
        return fail_memory(L);
    }
    A->pushboolean(L, 1);
    return 1;
}

// S.set_material(node, material id or nil) -> true | nil (not a geometry node, no material)
int s_set_material(lua::State* L) {
    LuaStore& s = store(L);
    int32_t id = handle(L, s, 1);
    if (!id || A->type(L, 2) != lua::kNumber || !s.is_geometry(id)) {
        A->pushnil(L);
        return 1;
    }
    s.mat[id - 1] = int32_t(A->tointegerx(L, 2, nullptr));
    A->pushboolean(L, 1);
    return 1;
}

void read12(lua::State* L, int first, double* m) {
    for (int i = 0; i < 12; ++i) m[i] = A->tonumberx(L, first + i, nullptr);
}

// S.premul(id, 12 numbers): the node's matrix (and close matrix) <- T * itself.
int s_premul(lua::State* L) {
    LuaStore& s = store(L);
    int32_t id = int32_t(A->tointegerx(L, 1, nullptr));
    double t[12], out[12];
    read12(L, 2, t);
    static const double kIdentity[12] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0};
    try {
        if (s.xf[id - 1] == 0) s.xf[id - 1] = s.block(kIdentity);
    } catch (const std::bad_alloc&) {
        return fail_memory(L);
    }
    double* b = &s.ms[size_t(s.xf[id - 1] - 1) * 12];
    mul(t, b, out);
    std::memcpy(b, out, sizeof out);
    auto close = s.xc.find(id);
    if (close != s.xc.end()) {
        double* bc = &s.ms[size_t(close->second - 1) * 12];
        mul(t, bc, out);
        std::memcpy(bc, out, sizeof out);
    }
    return 0;
}

// S.block(12 numbers) -> a new block
int s_block(lua::State* L) {
    double m[12];
    read12(L, 1, m);
    int32_t b;
    try {
        b = store(L).block(m);
    } catch (const std::bad_alloc&) {
        return fail_memory(L);
    }
    A->pushinteger(L, b);
    return 1;
}

// S.get(block) -> its 12 numbers (block 0: the identity)
int s_get(lua::State* L) {
    LuaStore& s = store(L);
    lua::Integer b = A->tointegerx(L, 1, nullptr);
    for (int i = 0; i < 12; ++i) A->pushnumber(L, b == 0 ? (i % 5 == 0 ? 1.0 : 0.0) : s.ms[size_t(b - 1) * 12 + i]);
    return 12;
}

// S.set(id, field, block): 'p' the joint pose, 'c' the close matrix; S.close_or_own(id)
int s_set(lua::State* L) {
    LuaStore& s = store(L);
    int32_t id = int32_t(A->tointegerx(L, 1, nullptr));
    const char* field = A->tolstring(L, 2, nullptr);
    int32_t b = int32_t(A->tointegerx(L, 3, nullptr));
    try {
        (field[0] == 'p' ? s.pose : s.xc)[id] = b;
    } catch (const std::bad_alloc&) {
        return fail_memory(L);
    }
    return 0;
}
int s_close_or_own(lua::State* L) {
    LuaStore& s = store(L);
    int32_t id = int32_t(A->tointegerx(L, 1, nullptr));
    auto c = s.xc.find(id);
    A->pushinteger(L, c != s.xc.end() ? c->second : s.xf[id - 1]);
    return 1;
}

// S.surface(id): the node has a texture or bump map; S.csg(id, a, b): its operands.
int s_surface(lua::State* L) {
    store(L).surf.insert(int32_t(A->tointegerx(L, 1, nullptr)));
    return 0;
}
int s_csg(lua::State* L) {
    LuaStore& s = store(L);
    int32_t id = int32_t(A->tointegerx(L, 1, nullptr));
    int32_t a = int32_t(A->tointegerx(L, 2, nullptr)), b = int32_t(A->tointegerx(L, 3, nullptr));
    s.ops[id] = {a, b};
    s.operand.insert(a);
    s.operand.insert(b);
    return 0;
}

// S.encode(source, line) -> where; S.decode(where) -> source, line
int s_encode(lua::State* L) {
    size_t len = 0;
    const char* src = A->tolstring(L, 1, &len);
    A->pushinteger(L, store(L).encode(std::string(src, len), A->tointegerx(L, 2, nullptr)));
    return 1;
}
int s_decode(lua::State* L) {
    auto [src, line] = store(L).decode(A->tointegerx(L, 1, nullptr));
    A->pushlstring(L, src.data(), src.size());
    A->pushinteger(L, line);
    return 2;
}

int s_gc(lua::State* L) {
    auto* p = static_cast<std::shared_ptr<LuaStore>*>(A->touserdata(L, 1));
    p->~shared_ptr<LuaStore>();
    return 0;
}

// S.metatables(node_mt, geometry_mt): the handles' metatables, kept in the registry.
int s_metatables(lua::State* L) {
    LuaStore& s = store(L);
    s.node_mt = A->topointer(L, 1);
    s.geometry_mt = A->topointer(L, 2);
    A->settop(L, 2);
    A->rawsetp(L, lua::kRegistryIndex, &kGeometryMt);
    A->rawsetp(L, lua::kRegistryIndex, &kNodeMt);
    return 0;
}

}  // namespace

void install_lua_store(std::uintptr_t state, const std::string& library, std::shared_ptr<LuaStore> s,
                       const std::string& global) {
    A = &lua::api(library);
    auto* L = reinterpret_cast<lua::State*>(state);
    int top = A->gettop(L);
    const std::pair<const char*, lua::CFunction> fns[] = {
        {"new", s_new},
        {"placed", s_placed},
        {"make", s_make},
        {"id", s_id},
        {"is_geometry", s_is_geometry},
        {"add_child", s_add_child},
        {"set_material", s_set_material},
        {"premul", s_premul},
        {"block", s_block},
        {"get", s_get},
        {"set", s_set},
        {"close_or_own", s_close_or_own},
        {"surface", s_surface},
        {"csg", s_csg},
        {"encode", s_encode},
        {"decode", s_decode},
        {"metatables", s_metatables},
    };
    A->createtable(L, 0, int(std::size(fns)));
    // The store's owner on the Lua side: a userdata holding a shared_ptr, freed by __gc.
    new (A->newuserdatauv(L, sizeof(std::shared_ptr<LuaStore>), 0)) std::shared_ptr<LuaStore>(std::move(s));
    A->createtable(L, 0, 2);
    A->pushcclosure(L, s_gc, 0);
    A->setfield(L, -2, "__gc");
    A->pushlstring(L, "store", 5);
    A->setfield(L, -2, "__metatable");
    A->setmetatable(L, -2);
    for (const auto& [name, fn] : fns) {
        A->pushvalue(L, -1);
        A->pushcclosure(L, fn, 1);
        A->setfield(L, -3, name);
    }
    A->settop(L, -2);
    A->setglobal(L, global.c_str());
    A->settop(L, top);
}

}  // namespace rt::bind
