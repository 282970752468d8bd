-- cornell_medium.lua: Mitsuba 3's Cornell box (scenes/cornell.lua, mi.cornell_box()) with a
-- sphere of homogeneous scattering medium (issue 17, item 6): centre (0, 0.1, 0.3), radius
-- 0.35, sigma_t 2.5, albedo 0.8, isotropic, inside an index-matched (null) boundary.
-- benchmarks/media.py compares rt's render with Mitsuba's volpath (docs/benchmarks.md).

local cornell = require 'lib.cornell_box'

local room = cornell.room()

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
          cornell.eye, cornell.view, cornell.up, cornell.fovy,
          {0, 0, 0}, {}, cornell.options())
