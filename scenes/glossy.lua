-- glossy.lua: glossy reflection and transmission (gr.material{roughness = r}).
-- Two rows of five balls on a checkerboard, in front of a striped wall. Roughness grows
-- from left to right: 0 (a perfect mirror / clear glass), 0.15, 0.3, 0.45, 0.6. The front
-- row are mirrors (reflect 0.9), the back row glass (transmit 1, ior 1.5). Each rough
-- ball traces glossy_samples = 16 rays through GGX microfacet normals (alpha = r^2) at
-- the first bounce, so the reflections and the view through the glass blur more and more.
-- A point light and some ambient light the diffuse floor and wall.

local scene = gr.node('scene')
local floor = gr.rectangle('floor')
floor:scale(14, 1, 14)
floor:translate(0, 0, -6)
floor:set_material(gr.material({0.9, 0.9, 0.9}, {0, 0, 0}, 1))
floor:set_texture(gr.checker{a = {0.9, 0.9, 0.85}, b = {0.25, 0.3, 0.4}, space = 'world'})
scene:add_child(floor)

local wall = gr.rectangle('wall')
wall:rotate('x', 90)
wall:scale(14, 5, 1)
wall:translate(0, 5, -11)
wall:set_material(gr.material({0.9, 0.9, 0.9}, {0, 0, 0}, 1))
wall:set_texture(gr.checker{a = {0.85, 0.3, 0.15}, b = {0.95, 0.85, 0.5}, scale = 2, space = 'world'})
scene:add_child(wall)

local roughness = {0, 0.15, 0.3, 0.45, 0.6}
for k = 1, 5 do
  local r = roughness[k]
  local x = -4.4 + 2.2 * (k - 1)
  local m = gr.nh_sphere('mirror' .. k, {x, 0.8, -4.2}, 0.8)
  m:set_material(gr.material{kd = {0.05, 0.05, 0.05}, ks = {0.5, 0.5, 0.5}, shininess = 60,
                             reflect = 0.9, roughness = r, glossy_samples = 16})
  scene:add_child(m)
  local g = gr.nh_sphere('glass' .. k, {x, 0.8, -7.8}, 0.8)
  g:set_material(gr.material{kd = {0, 0, 0}, ks = {0.6, 0.6, 0.6}, shininess = 120, transmit = 1, ior = 1.5,
                             roughness = r, glossy_samples = 16})
  scene:add_child(g)
end

local light = gr.light({-4, 9, 2}, {0.8, 0.8, 0.8}, {1, 0, 0})
gr.render(scene, 'glossy.png', 360, 200, {0, 4.5, 3.5}, {0, -0.42, -1}, {0, 1, 0}, 50,
          {0.3, 0.3, 0.3}, {light}, {spp = 4})
