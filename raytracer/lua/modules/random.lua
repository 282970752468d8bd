-- rt.random: a small deterministic generator for rt's procedural modules (and scenes), so
-- what they build depends on their seed alone: not on math.random's state, the machine or
-- the order other code draws numbers in. splitmix64 (Steele, Lea and Flood 2014) on Lua
-- 5.4's 64-bit integers, whose arithmetic wraps.
local random = {}

local Generator = {}
Generator.__index = Generator
Generator.__metatable = 'rt.random'

local function mix(z)
  z = (z ~ (z >> 30)) * -4658895280553007687   -- 0xbf58476d1ce4e5b9
  z = (z ~ (z >> 27)) * -7723592293110705685   -- 0x94d049bb133111eb
  return z ~ (z >> 31)
end
local GOLDEN = -7046029254386353131            -- 0x9e3779b97f4a7c15

-- A seed: any integer, or a float or string (hashed to one).
local function seed_integer(seed, what)
  if math.type(seed) == 'integer' then return seed end
  if type(seed) == 'number' then
    if seed ~= seed or seed == math.huge or seed == -math.huge then
      error((what or 'seed') .. ': a finite number expected, got ' .. tostring(seed), 3)
    end
    return math.tointeger(seed) or mix(string.unpack('<i8', string.pack('<d', seed)))
  end
  if type(seed) == 'string' then
    local h = 1469598103934665603   -- FNV-1a over the bytes
    for i = 1, #seed do h = (h ~ seed:byte(i)) * 1099511628211 end
    return h
  end
  error((what or 'seed') .. ': a number or string expected, got ' .. type(seed), 3)
end
random.seed_integer = seed_integer

-- A generator; its draws are a function of the seed only.
function random.new(seed)
  return setmetatable({ state = mix(seed_integer(seed or 1, 'random.new: seed')) }, Generator)
end

-- The k-th value of stream `seed`, without state: item k of a particle system or a
-- building gets the same numbers whatever else was drawn before it.
function random.at(seed, k)
  return random.new(mix(seed_integer(seed) + GOLDEN * (k + 1)))
end

function Generator:integer()
  self.state = self.state + GOLDEN
  return mix(self.state)
end

-- Uniform in [0, 1): the top 53 bits.
function Generator:uniform()
  return ((self:integer() >> 11) * 2.0 ^ -53)
end

-- Uniform in [a, b).
function Generator:range(a, b)
  return a + (b - a) * self:uniform()
end

-- Uniform in [-1, 1).
function Generator:signed()
  return 2 * self:uniform() - 1
end

return random
