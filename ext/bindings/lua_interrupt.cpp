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

namespace rt::bind {
namespace {

struct LuaState;
struct LuaDebug;
using Hook = void (*)(LuaState*, LuaDebug*);
using SetHook = void (*)(LuaState*, Hook, int, int);
using Error = int (*)(LuaState*, const char*, ...);
constexpr int kMaskCount = 1 << 3;  // LUA_MASKCOUNT

SetHook set_hook = nullptr;
Error raise_error = nullptr;

void stop(LuaState* L, LuaDebug*) { raise_error(L, "interrupted"); }

void resolve(const std::string& library) {
    if (set_hook) return;
    void* lib = dlopen(library.c_str(), RTLD_NOW | RTLD_NOLOAD);
    if (!lib) throw std::runtime_error("the Lua library is not loaded: " + library);
    set_hook = reinterpret_cast<SetHook>(dlsym(lib, "lua_sethook"));
    raise_error = reinterpret_cast<Error>(dlsym(lib, "luaL_error"));
    if (!set_hook || !raise_error) {
        set_hook = nullptr;
        throw std::runtime_error("no lua_sethook / luaL_error in " + library);
    }
}

}  // namespace

void bind_lua_interrupt(py::module_& m) {
    m.def(
        "lua_interrupt",
        [](std::uintptr_t state, const std::string& library, bool on) {
            resolve(library);
            auto* L = reinterpret_cast<LuaState*>(state);
            if (on)
                set_hook(L, stop, kMaskCount, 1);
            else
                set_hook(L, nullptr, 0, 0);
        },
        py::arg("state"), py::arg("library"), py::arg("on"),
        "Makes the Lua state at address `state` (string.format('%p', coroutine.running())) of "
        "the Lua library file `library` raise 'interrupted' at every instruction (on), or not (off). "
        "Safe to call from another thread while the state runs.");
}

}  // namespace rt::bind
