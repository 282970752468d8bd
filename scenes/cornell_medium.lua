-- cornell_medium.lua: Mitsuba 3's Cornell box (scenes/cornell.lua, mi.cornell_box()) with a
-- sphere of homogeneous scattering medium (issue 17, item 6): centre (0, 0.1, 0.3), radius
-- 0.35, sigma_t 2.5, albedo 0.8, isotropic, inside an index-matched (null) boundary.
-- benchmarks/media.py compares rt's render with Mitsuba's volpath (docs/benchmarks.md).
--
-- The box below is scenes/cornell.lua's, as it is there.

local white = gr.material{kd = {0.885809, 0.698859, 0.666422}}
local green = gr.material{kd = {0.105421, 0.37798, 0.076425}}
local red   = gr.material{kd = {0.570068, 0.0430135, 0.0443706}}
-- The light has the white BSDF too, and emits on its front (lower, -y) side.
local light_m = gr.material{kd = {0.885809, 0.698859, 0.666422}, emission = {18.387, 13.9873, 6.75357}}

local room = gr.node('cornell')

local function wall(name, material)
  local r = gr.rectangle(name)
  r:set_material(material)
  room:add_child(r)
  return r
end

local floor = wall('floor', white)     -- y = -1, facing up (+y): gr.rectangle as it is
floor:translate(0, -1, 0)

local ceiling = wall('ceiling', white) -- y = +1, facing down
ceiling:rotate('x', 180)
ceiling:translate(0, 1, 0)

local back = wall('back', white)       -- z = -1, facing the camera (+z)
back:rotate('x', 90)
back:translate(0, 0, -1)

local green_wall = wall('green-wall', green)  -- x = +1 (image right), facing -x
green_wall:rotate('z', 90)
green_wall:translate(1, 0, 0)

local red_wall = wall('red-wall', red)        -- x = -1 (image left), facing +x
red_wall:rotate('z', -90)
red_wall:translate(-1, 0, 0)

-- The light: 0.46 x 0.38 just under the ceiling (y = 0.99), x in [-0.23, 0.23],
-- z in [-0.18, 0.2], shining down.
local light = wall('light', light_m)
light:rotate('x', 180)
light:scale(0.23, 1, 0.19)
light:translate(0, 0.99, 0.01)

local function box(name, sx, sy, sz, degrees_y, tx, ty, tz)
  local b = gr.cube(name)
  b:set_material(white)
  b:translate(-0.5, -0.5, -0.5)        -- the unit cube centred on the origin ...
  b:scale(2 * sx, 2 * sy, 2 * sz)      -- ... as Mitsuba's [-1, 1]^3, scaled by Mitsuba's factors
  b:rotate('y', degrees_y)
  b:translate(tx, ty, tz)
  room:add_child(b)
end
box('small-box', 0.3, 0.3, 0.3, -17, 0.335, -0.7, 0.38)       -- 0.6 cube, right front
box('large-box', 0.3, 0.61, 0.3, 18.25, -0.33, -0.4, -0.28)   -- 0.6 x 1.22 x 0.6, left back

-- The sphere: its material is an index-matched boundary (transmit 1, ior 1), invisible
-- but for the medium it holds: sigma_s = albedo * sigma_t, sigma_a = the rest.
local sigma_t, albedo = 2.5, 0.8
local boundary = gr.material{kd = {0, 0, 0}, transmit = 1, ior = 1}
local smoke = gr.medium{sigma_a = sigma_t * (1 - albedo), sigma_s = sigma_t * albedo, g = 0}
local ball = gr.nh_sphere('medium-sphere', {0, 0.1, 0.3}, 0.35)
ball:set_material(boundary)
ball:set_medium(smoke)
room:add_child(ball)

gr.render(room, 'cornell_medium.png', 512, 512,
          {0, 0, 3.9}, {0, 0, -1}, {0, 1, 0}, 39.3077,
          {0, 0, 0}, {},
          {integrator = 'path', max_depth = 8, spp = 64, background = {0, 0, 0},
           filter = 'gaussian', tonemap = 'srgb'})
