-- The scene DAG. A gr call costs what Lua costs: the common calls (node and primitive
-- constructors, add_child, set_material, rotate, scale, translate) check their arguments
-- and build the node in one call of the store's C functions (ext/bindings/lua_store.cpp,
-- registered into this Lua state), with no Python object, no call into Python and no Lua
-- table per node. Only when a check fails (the error message is Python's, lua/gr.py) or
-- the call needs Python (meshes, textures, CSG, motion, joints) does it cross over.
--
-- The store keeps nodes as ids into compact C++ arrays; the script holds a small userdata
-- per node, with the node metatable (locked), so nothing the script makes is taken for a
-- node. gr.render's walk (the store's too) hands Python numpy arrays in bulk.
--
-- Loaded by prelude.lua with the chunk name of the prelude, so lua/hints.py's look at the
-- frames of a gr call sees these functions as rt's own. Every gr function here calls the
-- store as `local r = S.f(...)`, never as a tail call: the store reads the line of the
-- scene code two frames up.
local py, where, call, describe, node_mt, geometry_mt = ...
local type, tunpack = type, table.unpack
local mcos, msin, mrad, slower = math.cos, math.sin, math.rad, string.lower

local S = py.store
S.metatables(node_mt, geometry_mt)
local Snew, Splaced, Smake, Sid, Sadd_child, Sset_material, Spremul, encode, Sget, Sblock =
  S.new, S.placed, S.make, S.id, S.add_child, S.set_material, S.premul, S.encode, S.get, S.block

local C = py.kind_codes          -- shape name -> _core.ShapeKind value; node and joint below 0
local NODE, JOINT, CSG = C.node, C.joint, C.csg
local UNIT = { sphere = C.sphere, cube = C.box, cylinder = C.cylinder, cone = C.cone, disc = C.disc,
               rectangle = C.rectangle, plane = C.plane }

local function finite(x) return type(x) == 'number' and x == x and x - x == 0 end
-- Matrices. mul(a, b) is the 3x4 product of two affine matrices (an implicit last row
-- 0 0 0 1), each entry summed in a fixed order with no fused multiply-add, so a world
-- matrix has the same bits on every machine (the store's C++ mul sums the same way).
local function mul(a, b)
  local c = {}
  for i = 0, 2 do
    local a0, a1, a2, a3 = a[i * 4 + 1], a[i * 4 + 2], a[i * 4 + 3], a[i * 4 + 4]
    for j = 1, 3 do
      c[i * 4 + j] = a0 * b[j] + a1 * b[4 + j] + a2 * b[8 + j] + a3 * 0.0
    end
    c[i * 4 + 4] = a0 * b[4] + a1 * b[8] + a2 * b[12] + a3
  end
  return c
end
local IDENTITY = { 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0 }
-- The transforms as their 12 numbers (multiple values: no table made a call).
local function rotation(axis, degrees)
  local a = mrad(degrees)
  local c, s = mcos(a), msin(a)
  if axis == 'x' then return 1.0, 0.0, 0.0, 0.0, 0.0, c, -s, 0.0, 0.0, s, c, 0.0 end
  if axis == 'y' then return c, 0.0, s, 0.0, 0.0, 1.0, 0.0, 0.0, -s, 0.0, c, 0.0 end
  return c, -s, 0.0, 0.0, s, c, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0
end
local function scaling(x, y, z) return x, 0.0, 0.0, 0.0, 0.0, y, 0.0, 0.0, 0.0, 0.0, z, 0.0 end
local function translation(x, y, z) return 1.0, 0.0, 0.0, x, 0.0, 1.0, 0.0, y, 0.0, 0.0, 1.0, z end

local D = { encode = encode, decode = S.decode, mul = mul }
function D.id_of(h) return Sid(h) end
function D.is_geometry(id) return S.is_geometry(id) end

-- -- constructors ------------------------------------------------------------------------
local gr = {}
function gr.node(name, ...)
  local h = Snew(NODE, name)
  if h then return h end
  if h == false then h = Snew(NODE, name, encode(where())) return h end
  local src, line = where()
  h = Smake(NODE, call(py.node, src, line, name, ...), encode(src, line), 0)
  return h
end
for fname, code in pairs(UNIT) do
  local f = py[fname]
  gr[fname] = function(name, ...)
    local h = Snew(code, name)
    if h then return h end
    if h == false then h = Snew(code, name, encode(where())) return h end
    local src, line = where()
    h = Smake(code, call(f, src, line, name, ...), encode(src, line), 0)
    return h
  end
end
-- gr.nh_box and gr.nh_sphere: the call a scene makes millions of, one C call when good.
local function placed(code, f)
  return function(name, c, size, ...)
    local h = Splaced(code, name, c, size)
    if h then return h end
    if h == false then h = Splaced(code, name, c, size, encode(where())) return h end
    local src, line = where()
    local nm, x, y, z, s = call(f, src, line, name, c, size, ...)
    h = Smake(code, nm, encode(src, line), 0, x * 1.0, y * 1.0, z * 1.0, s * 1.0)
    return h
  end
end
gr.nh_sphere = placed(C.sphere, py.nh_sphere)
gr.nh_box = placed(C.box, py.nh_box)

function gr.joint(...)
  local src, line = where()
  local name, xinit, yinit = call(py.joint, src, line, ...)
  local h = Smake(JOINT, name, encode(src, line), 0)
  S.set(Sid(h), 'p', Sblock(tunpack(mul({ rotation('y', yinit) }, { rotation('x', xinit) }))))
  return h
end

-- A node whose checks and shape data are Python's (meshes, parametric shapes, CSG).
function D.python_node(src, line, name, shape, data)
  local h = Smake(C[shape], name, encode(src, line), data)
  return h
end
function D.csg_node(src, line, name, data, a, b)
  local h = Smake(CSG, name, encode(src, line), data)
  S.csg(Sid(h), a, b)
  return h
end

-- -- methods -------------------------------------------------------------------------------
local Node = {}
function Node.add_child(self, child)
  local ok = Sadd_child(self, child)
  if ok then return end
  if ok == false then Sadd_child(self, child, encode(where())) return end
  local src, line = where()
  call(py.add_child, src, line, D.ref(self), D.ref(child))   -- raises
end
function Node.set_material(self, m)
  local mid = D.material_id(m)
  if Sset_material(self, mid) then return end
  local src, line = where()
  mid = call(py.set_material, src, line, D.ref(self), D.ref(m))
  Sset_material(self, mid)
end
function Node.rotate(self, axis, degrees, ...)
  local id = Sid(self)
  local ax = type(axis) == 'string' and slower(axis)
  if not (id and (ax == 'x' or ax == 'y' or ax == 'z') and finite(degrees)) then
    local src, line = where()
    ax, degrees = call(py.rotate, src, line, D.ref(self), axis, degrees, ...)
  end
  Spremul(id, rotation(ax, degrees))
end
local function three(method, make)
  local f = py[method]
  Node[method] = function(self, x, y, z, ...)
    local id = Sid(self)
    if not (id and finite(x) and finite(y) and finite(z)) then
      local src, line = where()
      x, y, z = call(f, src, line, D.ref(self), x, y, z, ...)
    end
    Spremul(id, make(x * 1.0, y * 1.0, z * 1.0))
  end
end
three('scale', scaling)
three('translate', translation)
-- n:motion: Python checks the table and says what happens over the shutter, in order.
function Node.motion(self, ...)
  local src, line = where()
  local steps = table.pack(call(py.motion, src, line, D.ref(self), ...))
  local id = Sid(self)
  local m = IDENTITY
  local i = 1
  while i <= steps.n do
    local op = steps[i]
    if op == 'r' then
      m = mul({ rotation(steps[i + 1], steps[i + 2]) }, m)
      i = i + 3
    else
      local x, y, z = steps[i + 1], steps[i + 2], steps[i + 3]
      m = mul(op == 's' and { scaling(x, y, z) } or { translation(x, y, z) }, m)
      i = i + 4
    end
  end
  S.set(id, 'c', Sblock(tunpack(mul(m, { Sget(S.close_or_own(id)) }))))
end
-- n:keyframes: Python checks the keys, keeps the curves and gives the transform at the
-- frame's time, one more step of the node's transform (lua/animate.py).
function Node.keyframes(self, ...)
  local src, line = where()
  local m = table.pack(call(py.keyframes, src, line, D.ref(self), ...))
  Spremul(Sid(self), tunpack(m, 1, 12))
end
local function surface(method)
  local f = py[method]
  Node[method] = function(self, t, ...)
    local src, line = where()
    local path = type(t) == 'string' and t or nil
    call(f, src, line, D.ref(self), D.ref(t), path, ...)
    S.surface(Sid(self))
  end
end
surface('set_texture')
surface('set_bump')

D.gr, D.Node = gr, Node
return D
