-- caustics.lua: a glass ball on a pale floor under one small round lamp. The ball focuses
-- the lamp's light into a bright caustic on the floor beside its shadow. Rendered with the
-- photon-mapping integrator (direct light by light sampling, the ball by mirror and
-- refraction rays, the caustic from a photon map); `rt scenes/caustics.lua --integrator path`
-- renders the same scene by path tracing, which finds the caustic too, but needs many more
-- samples for it (docs/integrators.md compares the two).

local floor_m = gr.material{kd = {0.8, 0.78, 0.72}}
local glass = gr.material{kd = {0, 0, 0}, transmit = {1, 1, 1}, ior = 1.5}
local lamp_m = gr.material{kd = {0, 0, 0}, emission = {60, 55, 45}}

local root = gr.node('root')

local floor = gr.rectangle('floor')
floor:set_material(floor_m)
floor:scale(6, 1, 6)
root:add_child(floor)

local ball = gr.sphere('ball')
ball:set_material(glass)
ball:translate(0, 1, 0)
root:add_child(ball)

local lamp = gr.sphere('lamp')
lamp:set_material(lamp_m)
lamp:scale(0.3, 0.3, 0.3)
lamp:translate(-2.5, 4, -1)
root:add_child(lamp)

gr.render(root, 'caustics.png', 400, 300,
          {0, 5, 7}, {0, -4.2, -7}, {0, 1, 0}, 40,
          {0, 0, 0}, {},
          {integrator = 'photon', spp = 16, max_depth = 8, photons = 400000, photon_k = 60,
           background = {0, 0, 0}})
