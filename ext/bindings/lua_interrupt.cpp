// Stopping a running Lua script from another thread (the Ctrl-C of a scene script).
//
// A Lua hook checked at every instruction costs a script about half its speed, so rt sets
// none while a script runs. On Ctrl-C, a watcher thread (lua/runtime.py) installs one the
// way Lua's own interpreter does from its signal handler (lua_sethook may be called
// asynchronously): a hook on every instruction that raises an error. Every frame then
// fails at its next instruction, pcall handlers and finalizers too, so the script unwinds
// whatever it catches. The Lua library is lupa's own, found by its file: the functions are
// looked up in the already loaded library (RTLD_NOLOAD), never loaded a second time.
#include <dlfcn.h>

#include <cstdint>
#include <stdexcept>
#include <string>

#include "bindings/convert.h"
#include "bindings/lua_api.h"

namespace rt::bind {

const lua::Api& lua::api(const std::string& library) {
    static Api table{};
    static bool ready = false;
    if (ready) return table;
    void* lib = dlopen(library.c_str(), RTLD_NOW | RTLD_NOLOAD);
    if (!lib) throw std::runtime_error("the Lua library is not loaded: " + library);
    bool missing = false;
    auto get = [&](auto& fn, const char* name) {
        fn = reinterpret_cast<std::remove_reference_t<decltype(fn)>>(dlsym(lib, name));
        missing = missing || !fn;
    };
    get(table.sethook, "lua_sethook");
    get(table.error, "lua_error");
    get(table.errorf, "luaL_error");
    get(table.gettop, "lua_gettop");
    get(table.settop, "lua_settop");
    get(table.type, "lua_type");
    get(table.tonumberx, "lua_tonumberx");
    get(table.tointegerx, "lua_tointegerx");
    get(table.tolstring, "lua_tolstring");
    get(table.touserdata, "lua_touserdata");
    get(table.topointer, "lua_topointer");
    get(table.toboolean, "lua_toboolean");
    get(table.pushnil, "lua_pushnil");
    get(table.pushinteger, "lua_pushinteger");
    get(table.pushnumber, "lua_pushnumber");
    get(table.pushboolean, "lua_pushboolean");
    get(table.pushlstring, "lua_pushlstring");
    get(table.pushcclosure, "lua_pushcclosure");
    get(table.pushvalue, "lua_pushvalue");
    get(table.newuserdatauv, "lua_newuserdatauv");
    get(table.getmetatable, "lua_getmetatable");
    get(table.setmetatable, "lua_setmetatable");
    get(table.geti, "lua_geti");
    get(table.next, "lua_next");
    get(table.createtable, "lua_createtable");
    get(table.setfield, "lua_setfield");
    get(table.setglobal, "lua_setglobal");
    get(table.getstack, "lua_getstack");
    get(table.getinfo, "lua_getinfo");
    get(table.rawsetp, "lua_rawsetp");
    get(table.rawgetp, "lua_rawgetp");
    if (missing) throw std::runtime_error("the Lua C API is incomplete in " + library);
    ready = true;
    return table;
}

namespace {

const lua::Api* L_api = nullptr;

void stop(lua::State* L, lua::Debug*) { L_api->errorf(L, "interrupted"); }

}  // namespace

void bind_lua_interrupt(py::module_& m) {
    m.def(
        "lua_interrupt",
        [](std::uintptr_t state, const std::string& library, bool on) {
            L_api = &lua::api(library);
            auto* L = reinterpret_cast<lua::State*>(state);
            if (on)
                L_api->sethook(L, stop, lua::kMaskCount, 1);
            else
                L_api->sethook(L, nullptr, 0, 0);
        },
        py::arg("state"), py::arg("library"), py::arg("on"),
        "Makes the Lua state at address `state` (string.format('%p', coroutine.running())) of "
        "the Lua library file `library` raise 'interrupted' at every instruction (on), or not (off). "
        "Safe to call from another thread while the state runs.");
}

}  // namespace rt::bind
