// The few functions of the Lua 5.4 C API rt calls, found in lupa's own extension module.
//
// lupa links its Lua statically and loads it privately (RTLD_LOCAL), so the core cannot
// link a Lua of its own (a second Lua on the same state would corrupt it) nor name these
// functions directly: they are looked up once, by dlsym, in the already loaded library
// (RTLD_NOLOAD: never a second copy). Types and constants are Lua 5.4's (lua.h).
#pragma once

#include <cstddef>
#include <string>

namespace rt::bind::lua {

struct State;
using Number = double;
using Integer = long long;
using CFunction = int (*)(State*);

// lua.h's lua_Debug (5.4): the public fields, then room for the private ones.
struct Debug {
    int event;
    const char* name;
    const char* namewhat;
    const char* what;
    const char* source;
    size_t srclen;
    int currentline;
    int linedefined;
    int lastlinedefined;
    unsigned char nups, nparams;
    char isvararg, istailcall;
    unsigned short ftransfer, ntransfer;
    char short_src[60];
    void* i_ci;
    char spare[64];
};
using Hook = void (*)(State*, Debug*);

constexpr int kNil = 0, kBoolean = 1, kLightUserdata = 2, kNumber = 3, kString = 4, kTable = 5, kUserdata = 7;
constexpr int kRegistryIndex = -1000000 - 1000;  // LUA_REGISTRYINDEX
constexpr int kMaskCount = 1 << 3;               // LUA_MASKCOUNT
inline int upvalue(int i) { return kRegistryIndex - i; }

struct Api {
    void (*sethook)(State*, Hook, int, int);
    int (*error)(State*);
    int (*errorf)(State*, const char*, ...);  // luaL_error
    int (*gettop)(State*);
    void (*settop)(State*, int);
    int (*type)(State*, int);
    Number (*tonumberx)(State*, int, int*);
    Integer (*tointegerx)(State*, int, int*);
    const char* (*tolstring)(State*, int, size_t*);
    void* (*touserdata)(State*, int);
    const void* (*topointer)(State*, int);
    int (*toboolean)(State*, int);
    void (*pushnil)(State*);
    void (*pushinteger)(State*, Integer);
    void (*pushnumber)(State*, Number);
    void (*pushboolean)(State*, int);
    const char* (*pushlstring)(State*, const char*, size_t);
    void (*pushcclosure)(State*, CFunction, int);
    void (*pushvalue)(State*, int);
    void* (*newuserdatauv)(State*, size_t, int);
    int (*getmetatable)(State*, int);
    int (*setmetatable)(State*, int);
    int (*geti)(State*, int, Integer);
    int (*next)(State*, int);
    void (*createtable)(State*, int, int);
    void (*setfield)(State*, int, const char*);
    void (*setglobal)(State*, const char*);
    int (*getstack)(State*, int, Debug*);
    int (*getinfo)(State*, const char*, Debug*);
    void (*rawsetp)(State*, int, const void*);
    int (*rawgetp)(State*, int, const void*);
};

// The API of the Lua library file `library` (lupa's module), resolved on first use.
// Throws std::runtime_error when the library is not loaded or lacks a function.
const Api& api(const std::string& library);

}  // namespace rt::bind::lua
