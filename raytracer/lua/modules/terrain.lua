-- rt.terrain: fractal mountains (course notes 27) as one mesh. Midpoint displacement on a
-- square grid (the diamond-square algorithm of Fournier, Fussell and Carpenter 1982): the
-- corners get random heights, then each level sets the centre of every square (a diamond
-- step) and the midpoint of every edge (a square step) to the mean of its neighbours plus a
-- random offset, the offsets shrinking by `roughness` a level. Same seed, same mountain.
local random = require 'rt.random'

local terrain = {}

local function option(opts, key, default, check, expected)
  local v = opts[key]
  if v == nil then return default end
  if not check(v) then
    error('terrain.fractal: ' .. key .. ': ' .. expected .. ' expected, got ' .. tostring(v), 3)
  end
  return v
end
local function number(v) return type(v) == 'number' and v == v and v > -math.huge and v < math.huge end
local function positive(v) return number(v) and v > 0 end

-- terrain.fractal{size=, levels=, roughness=, height=, seed=, material=, name=, smooth=}
-- returns a mesh node (the grid in x and z, centred on the origin, heights in y from 0 to
-- `height`) and height(x, z), the surface's height there (bilinear between grid points).
function terrain.fractal(opts)
  if opts == nil then opts = {} end
  if type(opts) ~= 'table' then error('terrain.fractal: a table of options expected, got ' .. type(opts), 2) end
  local size = option(opts, 'size', 10, positive, 'a positive number')
  local levels = option(opts, 'levels', 6, function(v) return math.type(v) == 'integer' and v >= 1 and v <= 11 end,
                        'a whole number from 1 to 11')
  local roughness = option(opts, 'roughness', 0.5, function(v) return number(v) and v >= 0 and v <= 1 end,
                           'a number from 0 to 1')
  local height = option(opts, 'height', size / 4, positive, 'a positive number')
  local name = option(opts, 'name', 'terrain', function(v) return type(v) == 'string' end, 'a string')
  local smooth = option(opts, 'smooth', true, function(v) return type(v) == 'boolean' end, 'true or false')
  local rng = random.new(opts.seed or 1)

  local n = 1 << levels        -- cells a side
  local w = n + 1              -- grid points a side
  local h = {}
  local function at(i, j) return h[i * w + j + 1] end
  local function set(i, j, v) h[i * w + j + 1] = v end
  set(0, 0, rng:signed()); set(0, n, rng:signed()); set(n, 0, rng:signed()); set(n, n, rng:signed())
  local amplitude = 1.0
  local step = n
  while step > 1 do
    local half = step // 2
    amplitude = amplitude * roughness
    -- diamond step: the centre of each square
    for i = half, n - 1, step do
      for j = half, n - 1, step do
        local mean = (at(i - half, j - half) + at(i - half, j + half) + at(i + half, j - half) + at(i + half, j + half)) / 4
        set(i, j, mean + amplitude * rng:signed())
      end
    end
    -- square step: the midpoint of each edge, from the (up to four) points around it
    for i = 0, n, half do
      for j = (i + half) % step, n, step do
        local sum, count = 0, 0
        if i >= half then sum = sum + at(i - half, j); count = count + 1 end
        if i + half <= n then sum = sum + at(i + half, j); count = count + 1 end
        if j >= half then sum = sum + at(i, j - half); count = count + 1 end
        if j + half <= n then sum = sum + at(i, j + half); count = count + 1 end
        set(i, j, sum / count + amplitude * rng:signed())
      end
    end
    step = half
  end
  -- heights rescaled to [0, height]
  local lo, hi = math.huge, -math.huge
  for k = 1, w * w do lo = math.min(lo, h[k]); hi = math.max(hi, h[k]) end
  local scale = hi > lo and height / (hi - lo) or 0
  for k = 1, w * w do h[k] = (h[k] - lo) * scale end

  local cell = size / n
  local vertices, faces = {}, {}
  for i = 0, n do
    for j = 0, n do
      vertices[i * w + j + 1] = { j * cell - size / 2, at(i, j), i * cell - size / 2 }
    end
  end
  -- two triangles a cell, counter-clockwise seen from above (normals up); 0-based indices
  for i = 0, n - 1 do
    for j = 0, n - 1 do
      local a = i * w + j
      faces[#faces + 1] = { a, a + w, a + 1 }
      faces[#faces + 1] = { a + 1, a + w, a + w + 1 }
    end
  end
  local mesh = gr.mesh(name, vertices, faces, { smooth = smooth })
  if opts.material ~= nil then mesh:set_material(opts.material) end

  local function height_at(x, z)
    local u = math.max(0, math.min(n, (x + size / 2) / cell))
    local v = math.max(0, math.min(n, (z + size / 2) / cell))
    local j, i = math.min(n - 1, math.floor(u)), math.min(n - 1, math.floor(v))
    local fu, fv = u - j, v - i
    -- the triangle of the cell that (u, v) is in, as the mesh has it
    if fu + fv <= 1 then
      return at(i, j) + fu * (at(i, j + 1) - at(i, j)) + fv * (at(i + 1, j) - at(i, j))
    end
    return at(i + 1, j + 1) + (1 - fu) * (at(i + 1, j) - at(i + 1, j + 1)) + (1 - fv) * (at(i, j + 1) - at(i + 1, j + 1))
  end
  return mesh, height_at
end

return terrain
