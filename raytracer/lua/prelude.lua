-- Runs once in the unrestricted state, before any scene code. It receives the Python
-- bridge (a table of Python callables) and returns a function that makes the sandboxed
-- environment a scene script runs in. Scene code never sees `py`, `debug` or Python
-- objects: only plain Lua tables (materials, lights), node handles (userdata of the
-- store lua/dag.lua builds into) and the closures below.
local py = ...
local getinfo = debug.getinfo
local rawget = rawget
local setmetatable, type, select, tostring, error = setmetatable, type, select, tostring, error
local pcall, tpack, tunpack, tconcat = pcall, table.pack, table.unpack, table.concat
-- String functions are called as functions, never as methods: a script may replace the
-- string metatable, and the error path must still work.
local smatch, ssub = string.match, string.sub

-- The chunk and line of the scene code that called a gr function: the first frame above
-- the gr function (level 3) that runs in a scene file. Frames of C functions (pcall) and of
-- strings given to load() are skipped, so the line is one the user can open.
--
-- A gr call written as `return gr.f(...)` is a tail call: Lua has already dropped the
-- frame that made it, so the line found is where the enclosing function was called.
-- The line then goes to Python negated, and the message says so.
local function where()
  local tail = getinfo(2, 't').istailcall
  local src, line = '?', 0
  local first
  for level = 3, 40 do
    local info = getinfo(level, 'Sl')
    if not info then break end
    if info.what ~= 'C' then
      first = first or info
      if ssub(info.source, 1, 1) == '@' then first = info break end
    end
  end
  if first then src, line = first.source, first.currentline end
  if tail then line = -line end
  return src, line
end

-- Handles: a weak table from the Lua object given to the script to its Python id, so a
-- table the script forges is never taken for a material, light or texture. Nodes are
-- lua/dag.lua's own (ids into its arrays).
local handles = setmetatable({}, { __mode = 'k' })
local kinds = setmetatable({}, { __mode = 'k' })
local dag   -- lua/dag.lua, loaded below

local function describe(v)
  local k = kinds[v]
  if k then return 'a ' .. k end
  local id = dag.id_of(v)
  if id then return getmetatable(v) == 'node' and dag.is_geometry(id) and 'a geometry node' or 'a node' end
  local t = type(v)
  if t == 'nil' then return 'nil' end
  if t == 'number' then return 'the number ' .. tostring(v) end
  if t == 'string' then return "the string '" .. v .. "'" end
  if t == 'table' then return 'a table' end
  return 'a ' .. t
end

-- What Python gets for an argument that should be one of our objects: its id (an
-- integer >= 0) when it is one, a node's id negated, else a description (a string) for
-- the error message.
local function ref(v)
  local h = handles[v]
  if h then return h end
  local id = dag.id_of(v)
  if id then return -id end
  return describe(v)
end

local Node = {}
local node_mt = { __index = Node, __metatable = 'node' }
local geometry_mt = { __index = Node, __metatable = 'node' }
local material_mt = { __metatable = 'material' }
local texture_mt = { __metatable = 'texture' }
local light_mt = { __metatable = 'light' }
local medium_mt = { __metatable = 'medium' }

local function wrap(id, mt, kind, name)
  local obj = setmetatable({}, mt)
  handles[obj] = id
  kinds[obj] = kind
  return obj
end
node_mt.__tostring = function(n) return 'node #' .. tostring(dag.id_of(n)) end
geometry_mt.__tostring = function(n) return 'geometry node #' .. tostring(dag.id_of(n)) end
material_mt.__tostring = function(m) return 'material #' .. tostring(handles[m]) end
light_mt.__tostring = function(l) return 'light #' .. tostring(handles[l]) end
texture_mt.__tostring = function(t) return 'texture #' .. tostring(handles[t]) end
medium_mt.__tostring = function(m) return 'medium #' .. tostring(handles[m]) end

-- Calls a Python function of the bridge. A Python exception would reach the script's
-- pcall as a Python object; it leaves as its message (a string) instead. (A gr error stays
-- fatal whatever the script does with it: the runtime remembers it.)
local function call(f, ...)
  local r = tpack(pcall(f, ...))
  if not r[1] then error(tostring(r[2]), 0) end
  return tunpack(r, 2, r.n)
end

-- The DAG: nodes, their constructors and methods (lua/dag.lua, its store in C++). Loaded
-- with this chunk's name, so its gr functions are rt's own frames to lua/hints.py.
local chunkname = getinfo(1, 'S').source
dag = load(py.dag_lua, chunkname, 't')(py, where, call, describe, node_mt, geometry_mt)
dag.ref = ref
function dag.material_id(m) return kinds[m] == 'material' and handles[m] or nil end
local gr = dag.gr
for k, f in pairs(dag.Node) do Node[k] = f end

-- Constructors whose checks and shape data are Python's: it returns the name and the id of
-- the data (a mesh, a torus's tube radius, a blob's balls).
local function python_ctor(fname, shape)
  local f = py[fname]
  gr[fname] = function(...)
    local src, line = where()
    local name, data = call(f, src, line, ...)
    return dag.python_node(src, line, name, shape, data)
  end
end
python_ctor('torus', 'torus')
python_ctor('quadric', 'quadric')
python_ctor('blob', 'blob')
python_ctor('implicit_points', 'implicit')
python_ctor('bezier_patch', 'bezier')
python_ctor('patches', 'bezier')
python_ctor('volume', 'volume')
-- gr.implicit(name, f, options): Python checks the options and says where to sample; f is
-- called here, in Lua, at every grid point (a million calls cost no Python), and the
-- samples go to Python packed as doubles.
local spack, tunpack_ = string.pack, table.unpack
function gr.implicit(name, f, options, ...)
  local src, line = where()
  local n, x0, y0, z0, x1, y1, z1 = call(py.implicit_grid, src, line, name, f, options, ...)
  local dx, dy, dz = (x1 - x0) / (n - 1), (y1 - y0) / (n - 1), (z1 - z0) / (n - 1)
  local chunks, buf, k = {}, {}, 0
  local format = '<' .. string.rep('d', 256)
  for iz = 0, n - 1 do
    local z = z0 + iz * dz
    for iy = 0, n - 1 do
      local y = y0 + iy * dy
      for ix = 0, n - 1 do
        local x = x0 + ix * dx
        local v = f(x, y, z)
        if type(v) ~= 'number' or v ~= v then
          error(string.format('gr.implicit: f(%g, %g, %g) returned %s; a number expected', x, y, z,
                              v ~= v and 'nan' or describe(v)), 2)
        end
        k = k + 1
        buf[k] = v
        if k == 256 then
          chunks[#chunks + 1] = spack(format, tunpack_(buf, 1, 256))
          k = 0
        end
      end
    end
  end
  if k > 0 then chunks[#chunks + 1] = spack('<' .. string.rep('d', k), tunpack_(buf, 1, k)) end
  local nm, data = call(py.implicit, src, line, name, '\255' .. tconcat(chunks), n, x0, y0, z0, x1, y1, z1)
  return dag.python_node(src, line, nm, 'implicit', data)
end
-- gr.mesh(name, 'file.obj' [, options]), or the older gr.mesh(name, vertices, faces
-- [, options]) with the mesh inline (older.lua packs the tables for Python).
local older = load(py.older_lua, '=older.lua', 't')(py, where, call)
function gr.mesh(name, a, ...)
  local src, line = where()
  local nm, data
  if type(a) ~= 'table' then
    nm, data = call(py.mesh, src, line, name, a, ...)
  else
    local faces, options = ...
    local vtext, ttext, at, expected, value, given = older.pack_mesh(a, faces)
    nm, data = call(py.mesh_inline, src, line, name, vtext, ttext, options, at, expected, value, given,
                    select('#', ...) - 2)
  end
  return dag.python_node(src, line, nm, 'mesh', data)
end
-- gr.union(a, b) or gr.union(name, a, b): a leading string is the name, the rest operands.
for _, op in ipairs({ 'union', 'intersection', 'difference' }) do
  local f = py[op]
  gr[op] = function(...)
    local src, line = where()
    local n, first = select('#', ...), ...
    local name, a, b, extra
    if type(first) == 'string' then
      a, b = select(2, ...)
      name, extra = first, n - 3
    else
      a, b = ...
      extra = n - 2
    end
    if extra < 0 then extra = 0 end
    local nm, data = call(f, src, line, name, ref(a), ref(b), extra)
    return dag.csg_node(src, line, nm, data, dag.id_of(a), dag.id_of(b))
  end
end

function gr.material(...)
  local src, line = where()
  return wrap(call(py.material, src, line, ...), material_mt, 'material')
end

function gr.light(...)
  local src, line = where()
  return wrap(call(py.light, src, line, ...), light_mt, 'light')
end

-- gr.camera_path{...} (lua/animate.py): eye, view and up at the frame's time. The tables
-- it returns are remembered (weakly) with its path, so that gr.render given them blurs the
-- camera along the path over the shutter.
local camera_path_of = setmetatable({}, {__mode = 'k'})
function gr.camera_path(...)
  local src, line = where()
  local id, ex, ey, ez, vx, vy, vz, ux, uy, uz = call(py.camera_path, src, line, ...)
  local eye, view, up = { ex, ey, ez }, { vx, vy, vz }, { ux, uy, uz }
  camera_path_of[eye] = { id, view, up }
  return eye, view, up
end

-- Participating media (lua/media.py): gr.medium{...}, and n:set_medium(m) for the inside
-- of a closed solid (Python keeps which; the node is marked surfaced for flattening).
-- A density that is one of our objects (a procedural texture) goes as {__ref = its ref()}.
function gr.medium(spec, ...)
  local src, line = where()
  if type(spec) == 'table' and getmetatable(spec) == nil and handles[rawget(spec, 'density')] then
    local c = {}
    for k, v in pairs(spec) do c[k] = v end
    c.density = { __ref = ref(spec.density) }
    spec = c
  end
  return wrap(call(py.medium, src, line, spec, ...), medium_mt, 'medium')
end
function Node.set_medium(self, m, ...)
  local src, line = where()
  call(py.set_medium, src, line, ref(self), ref(m), ...)
  py.store.surface(dag.id_of(self))
end

function gr.render(root, ...)
  local src, line = where()
  local args = tpack(...)
  -- The 9th argument after root is the list of lights: hand Python their ids.
  -- Python is told which it is: one object ('one': a single light or a node, not a list,
  -- which Python says), a list, or any other value, as given.
  local lights, given = args[9], 'value'
  if handles[lights] or dag.id_of(lights) then
    args[9], given = ref(lights), 'one'
  elseif type(lights) == 'table' then
    local ids = {}
    for k, v in pairs(lights) do ids[k] = ref(v) end
    args[9], given = ids, 'list'
  end
  -- The options' medium (fog, lua/media.py) goes as ref() says it, in a copy of the table.
  local opts = args[10]
  if type(opts) == 'table' and getmetatable(opts) == nil and rawget(opts, 'medium') ~= nil then
    local c = {}
    for k, v in pairs(opts) do c[k] = v end
    c.medium = ref(opts.medium)
    args[10] = c
  end
  -- The eye, view and up of one gr.camera_path call: its path, for the camera's blur.
  local cp = camera_path_of[args[4]]
  local path_id = cp and cp[2] == args[5] and cp[3] == args[6] and cp[1] or false
  call(py.render, src, line, given, path_id, ref(root), tunpack(args, 1, args.n))
end

-- Textures (gr-api.md section 3): image and procedural texture objects (the node methods
-- that take them are lua/dag.lua's).
for _, name in ipairs({ 'texture', 'normal_map', 'checker', 'noise', 'marble', 'wood' }) do
  local f = py[name]
  gr[name] = function(...)
    local src, line = where()
    return wrap(call(f, src, line, ...), texture_mt, 'texture')
  end
end

-- Misspelt names fail at once with a suggestion instead of "attempt to call a nil value".
local function gr_names(t)
  local names = {}
  for k in pairs(t) do names[#names + 1] = k end
  return tconcat(names, ' ')
end
setmetatable(gr, { __metatable = 'gr', __index = function(_, k)
  error('gr.' .. tostring(k) .. ' does not exist' .. call(py.suggest, tostring(k), gr_names(gr)), 2)
end })
-- A method is found in Node itself (a plain table: no function call per lookup); only a
-- name Node lacks reaches Node's own __index, which says so with suggestions.
setmetatable(Node, { __metatable = false, __index = function(_, k)
  error("a node has no method '" .. tostring(k) .. "'" .. call(py.suggest, tostring(k), gr_names(Node)), 2)
end })
node_mt.__index = Node
geometry_mt.__index = Node

local function copy(t, drop)
  local c = {}
  for k, v in pairs(t) do
    if not (drop and drop[k]) then c[k] = v end
  end
  return c
end

-- Error handler for running scene code: every message leaves with a `chunk:line:` prefix
-- at a line of the scene's own files. An error that carries none (error(msg, 0), a C
-- function's error such as tostring's, error objects that are not strings), or one that
-- carries a line of rt's own Lua (this file, older.lua), gets the innermost frame in a
-- scene file, else the innermost Lua frame that is not rt's. An error object with a
-- __tostring shows as that text, as the standalone lua does.
local own = { [getinfo(1, 'S').short_src] = true, ['older.lua'] = true }
local dgetmetatable = debug.getmetatable
local function object_text(err)
  local mt = dgetmetatable(err)
  local show = type(mt) == 'table' and rawget(mt, '__tostring')
  if show then
    local ok, text = pcall(show, err)
    if ok and type(text) == 'string' then return text end
  end
  return 'error object is a ' .. type(err) .. ' value'
end
local function locate(err)
  local text
  if type(err) == 'string' then
    local src, rest = smatch(err, '^([^\n]-):%d+: (.*)$')
    if src and not own[src] then return err end
    text = rest or err
  else
    text = object_text(err)
  end
  local fallback
  for level = 2, 60 do
    local info = getinfo(level, 'Sl')
    if not info then break end
    if info.what ~= 'C' and info.currentline and info.currentline > 0 then
      if ssub(info.source, 1, 1) == '@' then return info.short_src .. ':' .. info.currentline .. ': ' .. text end
      if not own[info.short_src] then fallback = fallback or info end
    end
  end
  if fallback then return fallback.short_src .. ':' .. fallback.currentline .. ': ' .. text end
  return text
end

-- No hook runs in the main thread while a script runs (one checked at every instruction
-- would halve the script's speed): Ctrl-C installs one from another thread
-- (lua/interrupts.py). A coroutine has a state of its own, which that does not reach: a
-- count hook calls back into Python every million of its instructions, so Ctrl-C also
-- stops a script stuck in a loop inside one.
local tick = py.tick
local function hook() if call(tick) then error('interrupted') end end
local sethook = debug.sethook

local function run(fn)
  local result = table.pack(xpcall(fn, locate))
  return tunpack(result, 1, result.n)
end
-- The address of the main state, for lua_sethook from the watcher thread.
local main = coroutine.running()
local function state() return string.format('%p', main) end

-- Builds the environment of one scene run.
local function make_env()
  local env = {}
  for _, k in ipairs({ 'assert', 'error', 'ipairs', 'next', 'pairs', 'pcall', 'select', 'tonumber',
                       'tostring', 'type', 'xpcall', 'rawequal', 'rawget', 'rawset', 'rawlen',
                       'setmetatable', 'getmetatable', '_VERSION' }) do
    env[k] = _G[k]
  end
  -- No __gc finalizers: Lua runs them with hooks off (during a collection, or when the
  -- state is closed after the script), so one that loops could not be stopped by Ctrl-C.
  -- Lua marks a table for finalization only if its metatable has __gc (a raw field) when
  -- setmetatable is called, so refusing that here leaves no finalizer anywhere.
  function env.setmetatable(t, mt)
    if type(mt) == 'table' and rawget(mt, '__gc') ~= nil then
      error('setmetatable: __gc finalizers are not available to scene scripts (rt could not '
            .. 'interrupt one); use a to-be-closed variable (local x <close>) for clean-up', 2)
    end
    return setmetatable(t, mt)
  end
  env.math = copy(math)
  env.string = copy(string, { dump = true })
  env.string.gfind = string.gmatch  -- the Lua 5.0 name the older course helpers use
  -- Method calls on strings ("x"):rep(3) go through the string metatable: point it at the
  -- sandbox's copy, so string.dump is not reachable that way either.
  -- The metatable is locked (getmetatable('') is false) like every other one a script can
  -- see: rt's own Lua shares it, so a script must not be able to swap its methods.
  local string_mt = dgetmetatable('')
  string_mt.__index = env.string
  string_mt.__metatable = false
  env.table = copy(table)
  env.utf8 = copy(utf8)
  env.coroutine = copy(coroutine)
  -- Hooks belong to one coroutine: give each new one the Ctrl-C hook too.
  local create = coroutine.create
  function env.coroutine.create(f)
    local co = create(f)
    sethook(co, hook, '', 1000000)
    return co
  end
  function env.coroutine.wrap(f)
    local co = env.coroutine.create(f)
    return function(...)
      local r = tpack(coroutine.resume(co, ...))
      if not r[1] then error(r[2], 0) end
      return tunpack(r, 2, r.n)
    end
  end
  env.io = older.make_io()  -- read-only io.open and io.lines, inside the scene's folders
  env.os = { clock = os.clock, time = os.time, date = os.date, difftime = os.difftime }
  env.unpack = table.unpack  -- Lua 5.1 scenes call the global unpack
  env.gr = gr
  env._G = env

  function env.print(...)
    local n = select('#', ...)
    local parts = {}
    for i = 1, n do parts[i] = tostring((select(i, ...))) end
    call(py.print, tconcat(parts, '\t'))
  end

  -- Text chunks only (no bytecode), run in this environment unless another is given.
  function env.load(chunk, name, mode, e)
    if mode ~= nil and mode ~= 't' then
      error("load: only text chunks are allowed (mode 't'), got mode '" .. tostring(mode) .. "'", 2)
    end
    if type(chunk) == 'string' and chunk:byte(1) == 27 then
      error('load: binary (precompiled) chunks are not allowed', 2)
    end
    return load(chunk, name, 't', e or env)
  end

  -- Lua files next to the scene only: Python resolves and reads them (see runtime.py).
  local loaded = {}
  local function load_file(src, line, relpath, kind)
    local chunkname, text = call(py.read_lua, src, line, relpath, kind)
    local fn, err = load(text, chunkname, 't', env)
    if not fn then error(err, 0) end
    return fn
  end
  function env.dofile(path)
    local src, line = where()
    return load_file(src, line, path, 'dofile')()
  end
  function env.require(name)
    local src, line = where()
    if loaded[name] ~= nil then return loaded[name] end
    local result = load_file(src, line, name, 'require')(name)
    if result == nil then result = true end
    loaded[name] = result
    return result
  end
  env.package = { loaded = loaded }
  return env
end
return { make_env = make_env, run = run, dag = dag, state = state }
