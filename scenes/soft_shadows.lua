-- soft_shadows.lua: spherical point lights, gr.light's 4th argument {radius=, samples=}.
-- Three balls on a floor, twice: lit by a point light (hard shadows, the first image),
-- then by a spherical light of radius 1.2 at the same place, sampled by solid angle with
-- 16 shadow rays a lit point (penumbrae that widen away from each ball, the second image).

local floor_m = gr.material({0.8, 0.8, 0.78}, {0.1, 0.1, 0.1}, 10)
local colours = {{0.8, 0.25, 0.2}, {0.25, 0.6, 0.3}, {0.25, 0.35, 0.8}}

local scene = gr.node('scene')
local floor = gr.nh_box('floor', {-0.5, -1, -0.5}, 1)   -- y in [-1, 0] after the scale
floor:scale(30, 1, 30)
floor:translate(0, -1, -6)
floor:set_material(floor_m)
scene:add_child(floor)
for k = 0, 2 do
  local b = gr.nh_sphere('ball' .. k, {-2.4 + 2.4 * k, 0, -6}, 1)
  b:set_material(gr.material(colours[k + 1], {0.4, 0.4, 0.4}, 40))
  scene:add_child(b)
end

local hard = gr.light({-3, 6, -3}, {0.85, 0.85, 0.85}, {1, 0, 0})
local soft = gr.light({-3, 6, -3}, {0.85, 0.85, 0.85}, {1, 0, 0}, {radius = 1.2, samples = 16})
gr.render(scene, 'soft_shadows_hard.png', 320, 160, {0, 3, 2}, {0, -0.45, -1}, {0, 1, 0}, 45,
          {0.15, 0.15, 0.15}, {hard}, {spp = 16})
gr.render(scene, 'soft_shadows.png', 320, 160, {0, 3, 2}, {0, -0.45, -1}, {0, 1, 0}, 45,
          {0.15, 0.15, 0.15}, {soft}, {spp = 16})
