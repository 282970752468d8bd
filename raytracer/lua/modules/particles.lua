-- rt.particles: a particle system (course notes 27; Reeves 1983) evaluated at a time.
-- Particle k is born at start + k / rate and lives `lifetime` seconds, flying ballistically
-- from the emitter: its start point, direction and speed are drawn from stream (seed, k)
-- alone, so frame after frame of an animation shows the same particles moving on.
local random = require 'rt.random'

local particles = {}
local MAX_ALIVE = 1000000

local System = {}
System.__index = System
System.__metatable = 'rt.particles'

-- level: 3 from a module function, 4 from a helper inside one (the caller's line)
local function fail(message, level) error('particles.' .. message, level or 3) end
local function vec3(v, what)
  if type(v) ~= 'table' or type(v[1]) ~= 'number' or type(v[2]) ~= 'number' or type(v[3]) ~= 'number' then
    fail('system: ' .. what .. ': {x, y, z} expected, got ' .. tostring(v), 4)
  end
  return { v[1], v[2], v[3] }
end

-- particles.system{emitter=, radius=, rate=, lifetime=, velocity=, spread=, jitter=,
-- gravity=, size=, ground=, start=, seed=, material=, node=, name=}
--   emitter  {x, y, z}: where particles start ({0, 0, 0}); radius: a disc about it in the
--            xz plane they start in (0: the point)
--   rate     particles a second (100); lifetime seconds (2)
--   velocity {x, y, z} at birth ({0, 5, 0}); spread: the half-angle in degrees of the cone
--            about it their directions fill (15); jitter: their speeds vary by this fraction (0.1)
--   gravity  {x, y, z} acceleration ({0, -9.81, 0}); ground: a height below which they vanish
--   size     sphere radius (0.05), material: the spheres'; node: any node, instanced at each
--            particle instead of a sphere (as it is: not scaled)
--   start    the time the first particle is born (0); seed: the stream (1)
function particles.system(o)
  if type(o) ~= 'table' then fail('system: a table of options expected, got ' .. type(o)) end
  local function num(key, default, min)
    local v = o[key]
    if v == nil then return default end
    if type(v) ~= 'number' or v ~= v or v == math.huge or v == -math.huge or (min and v < min) then
      fail('system: ' .. key .. ': a finite number' .. (min and (' >= ' .. min) or '') .. ' expected, got ' .. tostring(v), 4)
    end
    return v
  end
  local s = setmetatable({}, System)
  s.emitter = o.emitter and vec3(o.emitter, 'emitter') or { 0, 0, 0 }
  s.velocity = o.velocity and vec3(o.velocity, 'velocity') or { 0, 5, 0 }
  s.gravity = o.gravity and vec3(o.gravity, 'gravity') or { 0, -9.81, 0 }
  s.radius, s.rate, s.lifetime = num('radius', 0, 0), num('rate', 100, 0), num('lifetime', 2, 0)
  s.spread, s.jitter, s.size = num('spread', 15, 0), num('jitter', 0.1, 0), num('size', 0.05, 0)
  s.ground, s.start = num('ground', nil), num('start', 0)
  s.seed = random.seed_integer(o.seed or 1)
  s.material, s.node, s.name = o.material, o.node, o.name or 'particles'
  if s.rate * s.lifetime > MAX_ALIVE then
    fail(string.format('system: rate * lifetime = %g particles alive at once; at most %d', s.rate * s.lifetime, MAX_ALIVE))
  end
  return s
end

-- A unit vector and two more across it.
local function frame(v)
  local len = math.sqrt(v[1] * v[1] + v[2] * v[2] + v[3] * v[3])
  if len == 0 then return { 0, 1, 0 }, { 1, 0, 0 }, { 0, 0, 1 }, 0 end
  local w = { v[1] / len, v[2] / len, v[3] / len }
  local a = math.abs(w[1]) < 0.9 and { 1, 0, 0 } or { 0, 1, 0 }
  local x = { a[2] * w[3] - a[3] * w[2], a[3] * w[1] - a[1] * w[3], a[1] * w[2] - a[2] * w[1] }
  local xl = math.sqrt(x[1] * x[1] + x[2] * x[2] + x[3] * x[3])
  x = { x[1] / xl, x[2] / xl, x[3] / xl }
  local y = { w[2] * x[3] - w[3] * x[2], w[3] * x[1] - w[1] * x[3], w[1] * x[2] - w[2] * x[1] }
  return w, x, y, len
end

-- The particles alive at `time`: a list of {x, y, z, age, k}.
function System:positions(time)
  if type(time) ~= 'number' or time ~= time then error('particles: at: a time (number) expected', 2) end
  local out = {}
  if self.rate <= 0 then return out end
  local w, x, y, speed = frame(self.velocity)
  local cos_max = math.cos(math.rad(math.min(self.spread, 180)))
  local first = math.max(0, math.ceil((time - self.lifetime - self.start) * self.rate))
  local last = math.floor((time - self.start) * self.rate)
  local e, g = self.emitter, self.gravity
  for k = first, last do
    local age = time - (self.start + k / self.rate)
    if age >= 0 and age < self.lifetime then
      local r = random.at(self.seed, k)
      -- a direction uniform in the cone about w, a speed, a start point on the disc
      local ct = 1 - r:uniform() * (1 - cos_max)
      local st, phi = math.sqrt(math.max(0, 1 - ct * ct)), 2 * math.pi * r:uniform()
      local v = speed * (1 + self.jitter * r:signed())
      local dx = (w[1] * ct + (x[1] * math.cos(phi) + y[1] * math.sin(phi)) * st) * v
      local dy = (w[2] * ct + (x[2] * math.cos(phi) + y[2] * math.sin(phi)) * st) * v
      local dz = (w[3] * ct + (x[3] * math.cos(phi) + y[3] * math.sin(phi)) * st) * v
      local rr, rp = self.radius * math.sqrt(r:uniform()), 2 * math.pi * r:uniform()
      local px = e[1] + rr * math.cos(rp) + dx * age + 0.5 * g[1] * age * age
      local py = e[2] + dy * age + 0.5 * g[2] * age * age
      local pz = e[3] + rr * math.sin(rp) + dz * age + 0.5 * g[3] * age * age
      if not self.ground or py >= self.ground then out[#out + 1] = { px, py, pz, age, k } end
    end
  end
  return out
end

-- A node holding the particles alive at `time` (spheres, or instances of opts' node).
function System:at(time)
  local root = gr.node(self.name)
  for _, q in ipairs(self:positions(time)) do
    if self.node then
      local at = gr.node(self.name .. q[5])
      at:translate(q[1], q[2], q[3])
      at:add_child(self.node)
      root:add_child(at)
    else
      local b = gr.nh_sphere(self.name .. q[5], { q[1], q[2], q[3] }, self.size)
      if self.material then b:set_material(self.material) end
      root:add_child(b)
    end
  end
  return root
end

return particles
