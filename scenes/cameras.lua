-- cameras.lua: one scene through the five lens types of gr.render's options table.
-- A checkerboard with a ring of eight coloured pillars (radius 4 about the origin) and a
-- mirror ball just off-centre.
--   1 pinhole (the classic camera), from outside the ring
--   2 ortho: parallel rays, the view as wide as the pinhole's at focal_distance (8): the
--     pillars keep their size however far they are, and their sides stay parallel
--   3 fisheye: equidistant, a 180-degree circle inscribed in the image, looking down
--   4 panorama: equirectangular, 360 x 180 degrees from the middle of the ring
--   5 thin lens focused on the near pillars (see also dof.lua)

local tile_a = gr.material({0.8, 0.78, 0.72}, {0.1, 0.1, 0.1}, 10)
local tile_b = gr.material({0.25, 0.27, 0.3}, {0.1, 0.1, 0.1}, 10)
local mirror = gr.material({0.05, 0.05, 0.05}, {0.8, 0.8, 0.8}, 200, 0.85)
local colours = {{0.85, 0.2, 0.2}, {0.9, 0.55, 0.1}, {0.85, 0.8, 0.2}, {0.3, 0.75, 0.3},
                 {0.2, 0.7, 0.75}, {0.2, 0.35, 0.85}, {0.55, 0.3, 0.8}, {0.85, 0.35, 0.65}}

local scene = gr.node('scene')
for i = 0, 13 do
  for j = 0, 13 do
    local t = gr.cube('tile_' .. i .. '_' .. j)
    t:scale(1, 0.2, 1)
    t:translate(-7 + i, -0.2, -7 + j)
    t:set_material((i + j) % 2 == 0 and tile_a or tile_b)
    scene:add_child(t)
  end
end
for k = 0, 7 do
  local a = k * math.pi / 4
  local p = gr.cube('pillar' .. k)
  p:translate(-0.5, 0, -0.5)
  p:scale(0.6, 2.2, 0.6)
  p:translate(4 * math.sin(a), 0, 4 * math.cos(a))
  p:set_material(gr.material(colours[k + 1], {0.3, 0.3, 0.3}, 30))
  scene:add_child(p)
end
local ball = gr.nh_sphere('ball', {1.2, 0.7, -0.8}, 0.7)
ball:set_material(mirror)
scene:add_child(ball)

local lights = {gr.light({-3, 9, 5}, {0.85, 0.8, 0.75}, {1, 0, 0}),
                gr.light({6, 5, -4}, {0.25, 0.3, 0.4}, {1, 0, 0})}
local amb = {0.25, 0.25, 0.25}
local eye, view = {0, 3.2, 8}, {0, -0.38, -1}

gr.render(scene, 'cameras_pinhole.png', 320, 200, eye, view, {0, 1, 0}, 55, amb, lights, {spp = 4})
gr.render(scene, 'cameras_ortho.png', 320, 200, eye, view, {0, 1, 0}, 55, amb, lights,
          {spp = 4, lens = {type = 'ortho', focal_distance = 8}})
gr.render(scene, 'cameras_fisheye.png', 240, 240, {0, 3.5, 0.01}, {0, -1, 0}, {0, 0, -1}, 55, amb, lights,
          {spp = 4, lens = {type = 'fisheye', fov = 180}})
gr.render(scene, 'cameras_panorama.png', 400, 200, {0, 1.2, 0.6}, {0, 0, -1}, {0, 1, 0}, 55, amb, lights,
          {spp = 4, lens = {type = 'panorama'}})
gr.render(scene, 'cameras_thin.png', 320, 200, eye, view, {0, 1, 0}, 55, amb, lights,
          {spp = 64, lens = {type = 'thin', aperture = 0.5, focal_distance = 5}})
