-- The scene DAG, kept in Lua. A gr call costs what Lua costs: the common calls (node and
-- primitive constructors, add_child, set_material, rotate, scale, translate) check their
-- arguments and build the node here, with no Python object and no call into Python. Only
-- when a check fails (the error message is Python's, lua/gr.py) or the call needs Python
-- (meshes, textures, CSG, motion, joints) does it cross over.
--
-- Nodes are integer ids into parallel arrays (a struct of arrays: 16 bytes a field a node,
-- no table per node). The script holds an empty table per node, mapped to its id by a weak
-- table, so a forged table is never taken for a node and a dropped handle costs nothing.
-- gr.render flattens here (lua/flatten.lua) and hands Python packed arrays in bulk.
--
-- Loaded by prelude.lua with the chunk name of the prelude, so lua/hints.py's look at the
-- frames of a gr call sees these functions as rt's own.
local py, where, call, describe, node_mt, geometry_mt = ...
local setmetatable, type, rawget, next, tunpack = setmetatable, type, rawget, next, table.unpack
local mcos, msin, mrad, slower, ssub, getinfo = math.cos, math.sin, math.rad, string.lower, string.sub, debug.getinfo

local C = py.kind_codes          -- shape name -> _core.ShapeKind value; node and joint below 0
local NODE, JOINT, CSG = C.node, C.joint, C.csg
local UNIT = { sphere = C.sphere, cube = C.box, cylinder = C.cylinder, cone = C.cone, disc = C.disc,
               rectangle = C.rectangle, plane = C.plane }

-- The store. A geometry node's KIND is its shape's code; AUX is its placement in P (nh
-- primitives: x, y, z, size) or its Python shape data (meshes, parametric shapes, CSG).
local KIND, NAME, WH, MAT, XF, AUX, MARK = {}, {}, {}, {}, {}, {}, {}
local XC, POSE, SURF, OPS, OPERAND = {}, {}, {}, {}, {}   -- sparse: close matrix, joint pose, surface,
                                                           -- a CSG node's operands, being one
local CH, CW = {}, {}          -- sparse: a parent's children and where each add_child was
local MS, P = {}, {}           -- matrices (12 numbers, 3x4 row-major, a block) and placements
local nodes, blocks, places = 0, 0, 0
local ID = setmetatable({}, { __mode = 'k' })   -- handle -> node id

-- Where a call was, in one integer: chunk number, line, tail-call flag.
local SRC, SRCS = {}, {}
local function encode(src, line)
  local k = SRC[src]
  if not k then k = #SRCS + 1; SRCS[k] = src; SRC[src] = k end
  if line < 0 then return k * 4294967296 + (-line) * 2 + 1 end
  return k * 4294967296 + line * 2
end
-- The location of the scene code that called a gr function, encoded, the quick way: the
-- caller's line and its function's chunk, kept per function. nil when the caller is not a
-- scene file's function (a C function, a load()ed string): the gr function then asks
-- prelude.lua's where(), which looks further. A node keeps no tail-call flag (only
-- messages about a call's own arguments use it, and those go through where()).
local CHUNK_OF = setmetatable({}, { __mode = 'k' })   -- function -> encode(source, 0) or false
local function here()
  local info = getinfo(3, 'fl')
  local f = info and info.func
  if not f then return nil end
  local base = CHUNK_OF[f]
  if base == nil then
    local s = getinfo(f, 'S')
    base = s.what ~= 'C' and ssub(s.source, 1, 1) == '@' and encode(s.source, 0)
    CHUNK_OF[f] = base
  end
  if base then return base + info.currentline * 2 end
end

local function decode(wh)
  local k, rest = wh // 4294967296, wh % 4294967296
  local line = rest // 2
  if rest % 2 == 1 then line = -line end
  return SRCS[k], line
end

local function new_node(kind, name, wh, aux)
  local id = nodes + 1
  nodes = id
  KIND[id], NAME[id], WH[id], MAT[id], XF[id], AUX[id], MARK[id] = kind, name, wh, -1, 0, aux, 0
  local h = setmetatable({}, kind >= C.mesh and geometry_mt or node_mt)
  ID[h] = id
  return h
end

local function finite(x) return type(x) == 'number' and x == x and x - x == 0 end
-- Matrices. mul(a, b) is the 3x4 product of two affine matrices (an implicit last row
-- 0 0 0 1), each entry summed in a fixed order with no fused multiply-add, so a world
-- matrix has the same bits on every machine (numpy's matmul goes through BLAS, which fuses
-- where the CPU can).
local function block(m)
  local b = blocks + 1
  blocks = b
  local o = (b - 1) * 12
  for i = 1, 12 do MS[o + i] = m[i] end
  return b
end
local IDENTITY = { 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0 }
local function get(b)
  if b == 0 then return IDENTITY end
  local o = (b - 1) * 12
  return { tunpack(MS, o + 1, o + 12) }
end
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

-- Block b <- A * block b, in place: mul's sums, written out.
local function premul(b, a1, a2, a3, a4, a5, a6, a7, a8, a9, a10, a11, a12)
  local o = (b - 1) * 12
  local b1, b2, b3, b4, b5, b6, b7, b8, b9, b10, b11, b12 = tunpack(MS, o + 1, o + 12)
  MS[o + 1], MS[o + 2] = a1 * b1 + a2 * b5 + a3 * b9 + a4 * 0.0, a1 * b2 + a2 * b6 + a3 * b10 + a4 * 0.0
  MS[o + 3], MS[o + 4] = a1 * b3 + a2 * b7 + a3 * b11 + a4 * 0.0, a1 * b4 + a2 * b8 + a3 * b12 + a4
  MS[o + 5], MS[o + 6] = a5 * b1 + a6 * b5 + a7 * b9 + a8 * 0.0, a5 * b2 + a6 * b6 + a7 * b10 + a8 * 0.0
  MS[o + 7], MS[o + 8] = a5 * b3 + a6 * b7 + a7 * b11 + a8 * 0.0, a5 * b4 + a6 * b8 + a7 * b12 + a8
  MS[o + 9], MS[o + 10] = a9 * b1 + a10 * b5 + a11 * b9 + a12 * 0.0, a9 * b2 + a10 * b6 + a11 * b10 + a12 * 0.0
  MS[o + 11], MS[o + 12] = a9 * b3 + a10 * b7 + a11 * b11 + a12 * 0.0, a9 * b4 + a10 * b8 + a11 * b12 + a12
end

-- M <- T * M (and the close matrix too: the classic calls act over the whole shutter). A
-- node's blocks are its own, updated in place.
local function premultiply(id, ...)
  local b = XF[id]
  if b == 0 then b = block(IDENTITY); XF[id] = b end
  premul(b, ...)
  if XC[id] then premul(XC[id], ...) end
end

local D = { encode = encode, decode = decode, mul = mul, get = get, block = block }
D.store = { KIND = KIND, NAME = NAME, WH = WH, MAT = MAT, XF = XF, AUX = AUX, MARK = MARK, XC = XC, POSE = POSE,
            SURF = SURF, OPS = OPS, OPERAND = OPERAND, CH = CH, CW = CW, MS = MS, P = P }
function D.count() return nodes, blocks, places end
function D.id_of(h) return ID[h] end

-- -- constructors ------------------------------------------------------------------------
local gr = {}
function gr.node(name, ...)
  if type(name) == 'string' then return new_node(NODE, name, here() or encode(where()), 0) end
  local src, line = where()
  return new_node(NODE, call(py.node, src, line, name, ...), encode(src, line), 0)
end
for fname, code in pairs(UNIT) do
  local f = py[fname]
  gr[fname] = function(name, ...)
    if type(name) == 'string' then return new_node(code, name, here() or encode(where()), 0) end
    local src, line = where()
    return new_node(code, call(f, src, line, name, ...), encode(src, line), 0)
  end
end
local function placed(code, f)
  return function(name, c, size, ...)
    local x, y, z
    if type(c) == 'table' then x, y, z = c[1], c[2], c[3] end
    local wh
    -- vec3(c) and finite(size), written out: this is the call a scene makes millions of.
    if type(name) == 'string' and type(x) == 'number' and type(y) == 'number' and type(z) == 'number'
        and type(size) == 'number' and x - x == 0 and y - y == 0 and z - z == 0 and size - size == 0
        and size > 0 and next(c, 3) == nil then
      x, y, z = x * 1.0, y * 1.0, z * 1.0
      wh = here() or encode(where())
    else
      local src, line = where()
      name, x, y, z, size = call(f, src, line, name, c, size, ...)
      wh = encode(src, line)
    end
    local k = places * 4
    P[k + 1], P[k + 2], P[k + 3], P[k + 4] = x, y, z, size * 1.0
    places = places + 1
    return new_node(code, name, wh, places)
  end
end
gr.nh_sphere = placed(C.sphere, py.nh_sphere)
gr.nh_box = placed(C.box, py.nh_box)

function gr.joint(...)
  local src, line = where()
  local name, xinit, yinit = call(py.joint, src, line, ...)
  local h = new_node(JOINT, name, encode(src, line), 0)
  POSE[ID[h]] = block(mul({ rotation('y', yinit) }, { rotation('x', xinit) }))
  return h
end

-- A node whose checks and shape data are Python's (meshes, parametric shapes, CSG).
function D.python_node(src, line, name, shape, data)
  return new_node(C[shape], name, encode(src, line), data)
end
function D.csg_node(src, line, name, data, a, b)
  local h = new_node(CSG, name, encode(src, line), data)
  OPS[ID[h]] = { a, b }
  OPERAND[a], OPERAND[b] = true, true
  return h
end

-- -- what Python reads ----------------------------------------------------------------------
-- The store in bulk for scene/flatten.py: per node (1 .. n) its kind, material, matrix
-- block and aux as int32, the matrix blocks and placements as float64, and the moving and
-- surfaced nodes (lists).
function D.arrays()
  local running = collectgarbage('isrunning')
  collectgarbage('stop')   -- as D.flatten: nothing here is garbage before it returns
  local r = table.pack(pcall(D.pack_arrays))
  if running then collectgarbage('restart') end
  if not r[1] then error(r[2], 0) end
  return table.unpack(r, 2, r.n)
end
function D.pack_arrays()
  local xc_ids, xc_blocks, surf = {}, {}, {}
  for id, b in pairs(XC) do xc_ids[#xc_ids + 1] = id; xc_blocks[#xc_blocks + 1] = b end
  for id in pairs(SURF) do surf[#surf + 1] = id end
  return D.binary(KIND, nodes, 'i4'), D.binary(MAT, nodes, 'i4'), D.binary(XF, nodes, 'i4'),
         D.binary(AUX, nodes, 'i4'), D.binary(MS, blocks * 12, 'd'), D.binary(P, places * 4, 'd'),
         D.binary(xc_ids, #xc_ids, 'i4'), D.binary(xc_blocks, #xc_blocks, 'i4'), D.binary(surf, #surf, 'i4')
end
-- One node, for Python's slow paths (messages, CSG operands): kind, name, where (chunk,
-- line), material, aux, matrix and close-matrix blocks, surfaced, joint pose block.
function D.info(id)
  local src, line = decode(WH[id])
  return KIND[id], NAME[id], src, line, MAT[id], AUX[id], XF[id], XC[id] or 0, SURF[id] or false, POSE[id] or 0
end
function D.is_geometry(id) return KIND[id] >= C.mesh end
function D.matrix(b) return tunpack(get(b)) end
function D.place(k) return P[k * 4 - 3], P[k * 4 - 2], P[k * 4 - 1], P[k * 4] end
function D.children(id)
  local list, wh = CH[id] or {}, CW[id] or {}
  local out = {}
  for j = 1, #list do
    local src, line = decode(wh[j])
    out[#out + 1] = list[j]
    out[#out + 1] = src
    out[#out + 1] = line
  end
  return out
end
function D.operands(id) local ops = OPS[id] return ops[1], ops[2] end

-- -- methods -------------------------------------------------------------------------------
local Node = {}
local function is_geometry(id) return KIND[id] >= C.mesh end
function Node.add_child(self, child)
  local p, c = ID[self], ID[child]
  if not (p and c and KIND[p] ~= CSG) then
    local src, line = where()
    call(py.add_child, src, line, D.ref(self), D.ref(child))   -- raises
    return
  end
  local list = CH[p]
  if not list then list = {}; CH[p] = list; CW[p] = {} end
  local k = #list + 1
  list[k] = c
  CW[p][k] = here() or encode(where())
end
function Node.set_material(self, m)
  local id, mid = ID[self], D.material_id(m)
  if not (id and mid and is_geometry(id)) then
    local src, line = where()
    mid = call(py.set_material, src, line, D.ref(self), D.ref(m))
  end
  MAT[id] = mid
end
function Node.rotate(self, axis, degrees, ...)
  local id = ID[self]
  local ax = type(axis) == 'string' and slower(axis)
  if not (id and (ax == 'x' or ax == 'y' or ax == 'z') and finite(degrees)) then
    local src, line = where()
    ax, degrees = call(py.rotate, src, line, D.ref(self), axis, degrees, ...)
  end
  premultiply(id, rotation(ax, degrees))
end
local function three(method, make)
  local f = py[method]
  Node[method] = function(self, x, y, z, ...)
    local id = ID[self]
    if not (id and finite(x) and finite(y) and finite(z)) then
      local src, line = where()
      x, y, z = call(f, src, line, D.ref(self), x, y, z, ...)
    end
    premultiply(id, make(x * 1.0, y * 1.0, z * 1.0))
  end
end
three('scale', scaling)
three('translate', translation)
-- n:motion: Python checks the table and says what happens over the shutter, in order.
function Node.motion(self, ...)
  local src, line = where()
  local steps = table.pack(call(py.motion, src, line, D.ref(self), ...))
  local id = ID[self]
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
  XC[id] = block(mul(m, get(XC[id] or XF[id])))
end
local function surface(method)
  local f = py[method]
  Node[method] = function(self, t, ...)
    local src, line = where()
    local path = type(t) == 'string' and t or nil
    call(f, src, line, D.ref(self), D.ref(t), path, ...)
    SURF[ID[self]] = true
  end
end
surface('set_texture')
surface('set_bump')

D.gr, D.Node = gr, Node
return D
