-- dof.lua: depth of field. A diagonal row of balls on a checkerboard, seen through a
-- thin lens of diameter 0.35 focused 4 units ahead, on the orange ball (the second, 3.9
-- units away along the view): the balls in front of it and behind it blur more the
-- farther they are from that plane, and so does the floor. 64 samples a pixel
-- (Owen-scrambled Sobol: film and lens are one 4-D net) and a Mitchell filter.

local tile_a = gr.material({0.85, 0.82, 0.76}, {0.2, 0.2, 0.2}, 20)
local tile_b = gr.material({0.20, 0.22, 0.26}, {0.2, 0.2, 0.2}, 20)
local colours = {{0.85, 0.25, 0.2}, {0.9, 0.6, 0.15}, {0.3, 0.7, 0.3}, {0.2, 0.5, 0.85},
                 {0.55, 0.3, 0.8}, {0.85, 0.3, 0.6}, {0.7, 0.7, 0.7}}

local scene = gr.node('scene')
for i = 0, 11 do
  for j = 0, 15 do
    local t = gr.cube('tile_' .. i .. '_' .. j)
    t:scale(1, 0.2, 1)
    t:translate(-6 + i, -0.2, -14 + j)
    t:set_material((i + j) % 2 == 0 and tile_a or tile_b)
    scene:add_child(t)
  end
end

-- Ball k is about 2.5 + 1.4 k units in front of the eye, along the view; radius 0.45.
for k = 0, 6 do
  local b = gr.nh_sphere('ball' .. k, {-1.3 + 0.55 * k, 0.45, 1.2 - 1.45 * k}, 0.45)
  b:set_material(gr.material(colours[k + 1], {0.5, 0.5, 0.5}, 40))
  scene:add_child(b)
end

gr.render(scene, 'dof.png', 480, 270, {-0.2, 1.1, 3.6}, {0, -0.18, -1}, {0, 1, 0}, 40,
          {0.25, 0.25, 0.25},
          {gr.light({-4, 8, 6}, {0.9, 0.85, 0.8}, {1, 0, 0}),
           gr.light({5, 4, 2}, {0.25, 0.3, 0.4}, {1, 0, 0})},
          {spp = 64, filter = 'mitchell',
           lens = {type = 'thin', aperture = 0.35, focal_distance = 4.0}})
