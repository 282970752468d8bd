-- rt.lsystem: Lindenmayer systems (course notes 27; Prusinkiewicz and Lindenmayer, "The
-- Algorithmic Beauty of Plants", ABOP). expand rewrites a string by its rules n times;
-- turtle reads the result as a 3D turtle's commands and builds cylinders (and leaves).
local random = require 'rt.random'

local lsystem = {}
local MAX_LENGTH = 10000000   -- symbols: a runaway rule set stops with a message, not an out-of-memory

-- level: 3 from a module function, 4 from a helper inside one (the caller's line)
local function fail(message, level) error('lsystem.' .. message, level or 3) end

-- expand(axiom, rules, n[, seed]): rules maps a one-character symbol to what replaces it:
-- a string; a list of {weight, string} choices (stochastic: drawn with the seed); or a
-- function(rng, symbol) returning a string (parametric or anything else). Symbols without
-- a rule stay. Deterministic per seed.
function lsystem.expand(axiom, rules, n, seed)
  if type(axiom) ~= 'string' then fail('expand: argument 1 (axiom): string expected, got ' .. type(axiom)) end
  if type(rules) ~= 'table' then fail('expand: argument 2 (rules): table expected, got ' .. type(rules)) end
  if math.type(n) ~= 'integer' or n < 0 then
    fail('expand: argument 3 (iterations): a whole number >= 0 expected, got ' .. tostring(n))
  end
  local rng = random.new(seed or 1)
  local plain, dynamic = {}, {}
  for symbol, rule in pairs(rules) do
    if type(symbol) ~= 'string' or #symbol ~= 1 then
      fail('expand: rules: keys must be one-character symbols, got ' .. tostring(symbol))
    end
    if type(rule) == 'string' then
      plain[symbol] = rule
    elseif type(rule) == 'function' then
      dynamic[symbol] = function(s)
        local r = rule(rng, s)
        if type(r) ~= 'string' then
          fail("expand: the rule for '" .. s .. "' returned " .. type(r) .. ', not a string', 6)   -- past gsub
        end
        return r
      end
    elseif type(rule) == 'table' then
      local total = 0
      for i, choice in ipairs(rule) do
        if type(choice) ~= 'table' or type(choice[1]) ~= 'number' or not (choice[1] >= 0) or type(choice[2]) ~= 'string' then
          fail("expand: rules['" .. symbol .. "'][" .. i .. ']: {weight, string} expected')
        end
        total = total + choice[1]
      end
      if not (total > 0) then fail("expand: rules['" .. symbol .. "']: the weights sum to 0") end
      dynamic[symbol] = function()
        local x, acc = rng:uniform() * total, 0
        for _, choice in ipairs(rule) do
          acc = acc + choice[1]
          if x < acc then return choice[2] end
        end
        return rule[#rule][2]
      end
    else
      fail("expand: rules['" .. symbol .. "']: a string, a list of {weight, string} or a function expected, got "
           .. type(rule))
    end
  end
  local s = axiom
  for _ = 1, n do
    if next(dynamic) == nil then
      s = s:gsub('.', plain)   -- all rules are strings: one C pass
    else
      s = s:gsub('.', function(c) local d = dynamic[c]; if d then return d(c) end; return plain[c] end)
    end
    if #s > MAX_LENGTH then
      fail(string.format('expand: the string grew past %d symbols after %d of %d iterations; use fewer', MAX_LENGTH, _, n))
    end
  end
  return s
end

-- Vector helpers on {x, y, z}.
local function add(a, b, k) return { a[1] + k * b[1], a[2] + k * b[2], a[3] + k * b[3] } end
local function rotate(a, b, c, s)  -- (a cos + b sin, -a sin + b cos): a, b turned in their plane
  return { a[1] * c + b[1] * s, a[2] * c + b[2] * s, a[3] * c + b[3] * s },
         { -a[1] * s + b[1] * c, -a[2] * s + b[2] * c, -a[3] * s + b[3] * c }
end

-- The two rotations (degrees) that turn the y axis onto unit vector h: about z by tilt,
-- then about y by turn (an object's own y axis is a cylinder's axis).
local deg = 180 / math.pi
local function aim(h)
  local tilt = math.acos(math.max(-1, math.min(1, h[2]))) * deg
  local turn = math.atan(h[3], -h[1]) * deg
  return tilt, turn
end

-- Places node n (a unit object along its y axis from -1 to 1) from p along h, length len,
-- radius r.
local function place_segment(n, p, h, len, r)
  local tilt, turn = aim(h)
  n:scale(r, len / 2, r)
  n:rotate('z', tilt)
  n:rotate('y', turn)
  n:translate(p[1] + h[1] * len / 2, p[2] + h[2] * len / 2, p[3] + h[3] * len / 2)
end

-- turtle(string, opts) -> node, segments. The turtle starts at opts.origin heading up (+y)
-- and reads (ABOP's symbols): F or G forward one step drawing a cylinder, f forward without
-- drawing, + and - turn about the up vector, & and ^ pitch, \ and / roll (by opts.angle
-- degrees), | turn around, [ and ] push and pop the state (a branch: its step and radius
-- are multiplied by opts.shrink), ! multiplies the radius by opts.shrink, and L places
-- opts.leaf (any node, instanced) along the heading. Other symbols do nothing.
-- opts: angle (25), step (1), radius (0.1), shrink (0.7), origin ({0, 0, 0}), material,
-- leaf, name ('lsystem').
function lsystem.turtle(s, opts)
  if type(s) ~= 'string' then fail('turtle: argument 1: string expected, got ' .. type(s)) end
  opts = opts or {}
  if type(opts) ~= 'table' then fail('turtle: argument 2 (options): table expected, got ' .. type(opts)) end
  local function num(key, default)
    local v = opts[key]
    if v == nil then return default end
    if type(v) ~= 'number' or v ~= v or v == math.huge or v == -math.huge then
      fail('turtle: ' .. key .. ': a finite number expected, got ' .. tostring(v), 4)
    end
    return v
  end
  local angle = num('angle', 25) / deg
  local step, radius, shrink = num('step', 1), num('radius', 0.1), num('shrink', 0.7)
  local origin = opts.origin or { 0, 0, 0 }
  local material, leaf = opts.material, opts.leaf
  local name = opts.name or 'lsystem'
  local ca, sa = math.cos(angle), math.sin(angle)

  local root = gr.node(name)
  local p, h, l, u = { origin[1], origin[2], origin[3] }, { 0, 1, 0 }, { -1, 0, 0 }, { 0, 0, 1 }
  local len, r = step, radius
  local stack, segments, leaves = {}, 0, 0
  for i = 1, #s do
    local c = s:byte(i)
    if c == 70 or c == 71 then            -- F, G
      segments = segments + 1
      local seg = gr.cylinder(name .. segments)
      place_segment(seg, p, h, len, r)
      if material then seg:set_material(material) end
      root:add_child(seg)
      p = add(p, h, len)
    elseif c == 102 then                  -- f
      p = add(p, h, len)
    elseif c == 43 then h, l = rotate(h, l, ca, sa)       -- +: about U
    elseif c == 45 then h, l = rotate(h, l, ca, -sa)      -- -
    elseif c == 38 then h, u = rotate(h, u, ca, -sa)      -- &: about L, pitch down
    elseif c == 94 then h, u = rotate(h, u, ca, sa)       -- ^
    elseif c == 92 then l, u = rotate(l, u, ca, sa)       -- \: about H, roll
    elseif c == 47 then l, u = rotate(l, u, ca, -sa)      -- /
    elseif c == 124 then h, l = { -h[1], -h[2], -h[3] }, { -l[1], -l[2], -l[3] }  -- |
    elseif c == 91 then                   -- [
      stack[#stack + 1] = { p, h, l, u, len, r }
      len, r = len * shrink, r * shrink
    elseif c == 93 then                   -- ]
      local top = stack[#stack]
      if not top then fail('turtle: a ] at symbol ' .. i .. ' closes no [') end
      stack[#stack] = nil
      p, h, l, u, len, r = top[1], top[2], top[3], top[4], top[5], top[6]
    elseif c == 33 then                   -- !
      r = r * shrink
    elseif c == 76 and leaf then          -- L
      leaves = leaves + 1
      local at = gr.node(name .. '_leaf' .. leaves)
      local tilt, turn = aim(h)
      at:scale(len, len, len)
      at:rotate('z', tilt)
      at:rotate('y', turn)
      at:translate(p[1], p[2], p[3])
      at:add_child(leaf)
      root:add_child(at)
    end
  end
  return root, segments
end

return lsystem
