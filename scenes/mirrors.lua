-- mirrors.lua: mirror reflection (the 4th gr.material argument). Two parallel mirror
-- walls face each other, so the spheres and the torus between them repeat into the
-- distance, each bounce dimmer (reflectivity 0.9, and at most 5 bounces by default).
-- A gold mirror sphere (reflectivity {0.9, 0.7, 0.3}) and a half-silvered floor add
-- tinted and weak reflections; the lamp between the walls falls off with distance.

local glass_wall = gr.material({0.02, 0.02, 0.02}, {0.0, 0.0, 0.0}, 1, 0.9)
local gold       = gr.material({0.10, 0.08, 0.03}, {0.8, 0.7, 0.4}, 150, {0.9, 0.7, 0.3})
local floor_mat  = gr.material({0.35, 0.33, 0.30}, {0.2, 0.2, 0.2}, 30, 0.25)
local red        = gr.material({0.85, 0.15, 0.10}, {0.5, 0.5, 0.5}, 50)
local green      = gr.material({0.15, 0.70, 0.25}, {0.5, 0.5, 0.5}, 50)
local blue       = gr.material({0.15, 0.30, 0.85}, {0.7, 0.7, 0.7}, 90)
local frame_mat  = gr.material({0.30, 0.20, 0.12}, {0.1, 0.1, 0.1}, 10)

local room = gr.node('room')

local floor = gr.cube('floor')
floor:translate(-0.5, -1, -0.5)
floor:scale(6, 0.2, 16)
floor:set_material(floor_mat)
room:add_child(floor)

-- The two mirror walls at x = -3 and x = +3, each in a wooden frame. One wall is built
-- and instanced twice, the second turned 180 degrees about y.
local wall = gr.node('wall')
local pane = gr.cube('pane')
pane:translate(0, 0, -0.5)
pane:scale(0.1, 3.2, 16)
pane:set_material(glass_wall)
wall:add_child(pane)
local sill = gr.cube('sill')
sill:translate(0, 0, -0.5)
sill:scale(0.25, 0.2, 16)
sill:set_material(frame_mat)
wall:add_child(sill)
for side, x in ipairs({-3.1, 3.1}) do
  local holder = gr.node('wall_' .. side)
  if x > 0 then holder:rotate('y', 180) end
  holder:translate(x, 0, 0)
  holder:add_child(wall)
  room:add_child(holder)
end

local ball = gr.nh_sphere('gold_ball', {0.9, 0.9, -1.5}, 0.9)
ball:set_material(gold)
room:add_child(ball)

local balls = {
  {'red_ball',   {-1.4, 0.55, 0.3}, 0.55, red},
  {'green_ball', {-0.6, 0.35, 1.8}, 0.35, green},
}
for _, b in ipairs(balls) do
  local name, centre, radius, mat = table.unpack(b)
  local s = gr.nh_sphere(name, centre, radius)
  s:set_material(mat)
  room:add_child(s)
end

local ring = gr.mesh('ring', 'meshes/torus.obj')
ring:scale(0.6, 0.6, 0.6)
ring:rotate('X', 90)
ring:rotate('Y', 30)
ring:translate(-0.9, 0.81, -3.4)
ring:set_material(blue)
room:add_child(ring)

local lamp = gr.light({0, 4.5, 1.0}, {1.4, 1.3, 1.2}, {0.6, 0.08, 0.02})
local far  = gr.light({2, 6, 12}, {0.4, 0.4, 0.45}, {1, 0, 0})

gr.render(room, 'mirrors.png', 400, 300,
          {2.5, 2.0, 5.5}, {-0.75, -0.25, -1}, {0, 1, 0}, 50,
          {0.15, 0.15, 0.15}, {lamp, far,})
