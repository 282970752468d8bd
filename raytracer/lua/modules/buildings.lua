-- rt.buildings: buildings from a split grammar (course notes 27; Wonka et al. 2003, Mueller
-- et al. 2006, "Procedural modeling of buildings"). A scope is a box {origin, size}; rules
-- split scopes along an axis into parts (absolute sizes, or relative shares `'1r'` of what
-- is left), repeat a part as often as fits, and finally make boxes. building{...} is a
-- facade grammar written with them: floors, each floor's four facades, a facade's tiles,
-- a tile's wall, window (with sill) or, on the ground floor, door; a roof slab on top.
local random = require 'rt.random'

local buildings = {}
local AXES = { x = 1, y = 2, z = 3 }

-- level: 3 from a module function, 4 from a helper inside one (the caller's line)
local function fail(message, level) error('buildings.' .. message, level or 3) end

function buildings.scope(origin, size)
  return { origin = { origin[1], origin[2], origin[3] }, size = { size[1], size[2], size[3] } }
end

-- split(scope, axis, sizes) -> list of scopes along axis ('x', 'y' or 'z'): a number is an
-- absolute size, a string 'Nr' a relative share of what the absolute sizes leave.
function buildings.split(scope, axis, sizes)
  local a = AXES[axis]
  if not a then fail("split: axis 'x', 'y' or 'z' expected, got " .. tostring(axis)) end
  local fixed, shares = 0, 0
  for i, s in ipairs(sizes) do
    if type(s) == 'number' then fixed = fixed + s
    else
      local r = type(s) == 'string' and tonumber(s:match('^([%d.]+)r$'))
      if not r then fail('split: sizes[' .. i .. "]: a number or a share like '1r' expected, got " .. tostring(s)) end
      shares = shares + r
    end
  end
  local left = math.max(0, scope.size[a] - fixed)
  local out, at = {}, scope.origin[a]
  for _, s in ipairs(sizes) do
    local len = type(s) == 'number' and s or (shares > 0 and left * tonumber(s:match('^([%d.]+)r$')) / shares or 0)
    local part = buildings.scope(scope.origin, scope.size)
    part.origin[a], part.size[a] = at, len
    out[#out + 1] = part
    at = at + len
  end
  return out
end

-- repeat_split(scope, axis, size) -> the scope cut into as many equal parts as fit, each
-- as close to `size` as a whole number of them allows (at least one).
function buildings.repeat_split(scope, axis, size)
  local a = AXES[axis]
  if not a then fail("repeat_split: axis 'x', 'y' or 'z' expected, got " .. tostring(axis)) end
  local n = math.max(1, math.floor(scope.size[a] / size + 0.5))
  local sizes = {}
  for i = 1, n do sizes[i] = '1r' end
  return buildings.split(scope, axis, sizes)
end

-- box(scope, material, name) -> a cube node filling the scope.
function buildings.box(scope, material, name)
  local b = gr.cube(name or 'box')
  b:scale(scope.size[1], scope.size[2], scope.size[3])
  b:translate(scope.origin[1], scope.origin[2], scope.origin[3])
  if material then b:set_material(material) end
  return b
end

local function default_materials()
  return {
    wall = gr.material({ 0.75, 0.68, 0.58 }, { 0.05, 0.05, 0.05 }, 5),
    window = gr.material({ 0.15, 0.2, 0.3 }, { 0.6, 0.6, 0.6 }, 80),
    frame = gr.material({ 0.9, 0.9, 0.88 }, { 0.1, 0.1, 0.1 }, 10),
    door = gr.material({ 0.35, 0.2, 0.1 }, { 0.1, 0.1, 0.1 }, 10),
    roof = gr.material({ 0.35, 0.33, 0.33 }, { 0.05, 0.05, 0.05 }, 5),
  }
end

-- building{width=, depth=, floors=, floor_height=, tile_width=, origin=, seed=, materials=,
-- name=} -> a node: a block `width` (x) by `depth` (z) on origin ({0, 0, 0}), `floors`
-- floors (3) of floor_height (3), facades tiled about every tile_width (2.5). The seed picks
-- the window proportions, the door's tile and the roof's height. materials: any of wall,
-- window, frame, door, roof.
function buildings.building(o)
  if type(o) ~= 'table' then fail('building: a table of options expected, got ' .. type(o)) end
  local function num(key, default)
    local v = o[key]
    if v == nil then return default end
    if type(v) ~= 'number' or not (v > 0) or v == math.huge then
      fail('building: ' .. key .. ': a positive number expected, got ' .. tostring(v), 4)
    end
    return v
  end
  local width, depth, floor_h, tile_w = num('width', 10), num('depth', 8), num('floor_height', 3), num('tile_width', 2.5)
  local floors = o.floors or 3
  if math.type(floors) ~= 'integer' or floors < 1 then
    fail('building: floors: a whole number >= 1 expected, got ' .. tostring(floors))
  end
  local origin = o.origin or { 0, 0, 0 }
  local rng = random.new(o.seed or 1)
  local m = default_materials()
  for k, v in pairs(o.materials or {}) do m[k] = v end
  local name = o.name or 'building'
  local window_w, window_h = rng:range(0.35, 0.6), rng:range(0.45, 0.65)
  local roof_h = rng:range(0.2, 0.8)
  local root = gr.node(name)
  local count = 0
  local function emit(scope, material)
    count = count + 1
    root:add_child(buildings.box(scope, material, name .. count))
  end

  -- the mass: walls as one block, the floors' facades in front of it
  local mass = buildings.scope(origin, { width, floor_h * floors, depth })
  emit(mass, m.wall)
  local top = buildings.scope({ origin[1] - 0.1, origin[2] + floor_h * floors, origin[3] - 0.1 },
                              { width + 0.2, roof_h, depth + 0.2 })
  emit(top, m.roof)
  local door_tile = nil
  local levels = buildings.split(mass, 'y', (function() local t = {} for i = 1, floors do t[i] = '1r' end return t end)())
  -- each facade: its scope's across axis, and which side (the face at the scope's low or high end)
  local faces = { { 'x', 'z', 1 }, { 'x', 'z', 0 }, { 'z', 'x', 1 }, { 'z', 'x', 0 } }
  local t = 0.06   -- how far windows and doors stand out of the wall
  for f, level in ipairs(levels) do
    for side, face in ipairs(faces) do
      local across, out, high = face[1], AXES[face[2]], face[3]
      local tiles = buildings.repeat_split(level, across, tile_w)
      if f == 1 and side == 1 then door_tile = door_tile or (1 + (rng:integer() >> 1) % #tiles) end
      for i, tile in ipairs(tiles) do
        -- a thin scope on the facade's plane, standing out by t
        tile.size[out] = t
        tile.origin[out] = high == 1 and (mass.origin[out] + mass.size[out]) or (mass.origin[out] - t)
        local cols = buildings.split(tile, across, { '1r', tile.size[AXES[across]] * window_w, '1r' })
        if f == 1 and side == 1 and i == door_tile then
          local rows = buildings.split(cols[2], 'y', { 0.8 * floor_h, '1r' })
          emit(rows[1], m.door)
        else
          local rows = buildings.split(cols[2], 'y', { '1r', floor_h * window_h, '1r' })
          emit(rows[2], m.window)
          local sill = rows[1]
          sill.origin[2], sill.size[2] = sill.origin[2] + sill.size[2] - 0.08, 0.08
          sill.size[out] = 2 * t
          if high == 0 then sill.origin[out] = sill.origin[out] - t end
          emit(sill, m.frame)
        end
      end
    end
  end
  return root, count
end

return buildings
