-- A caustic seen in a mirror (benchmarks/mlt_wins.py --scene mirror_caustic; issue 16 item 5b):
-- a closed room, a glass ball on its floor, one small round lamp, and a mirror on the wall
-- the camera faces. The ball focuses the lamp onto the floor behind the camera, and the
-- camera sees that caustic only in the mirror: its light follows lamp -> glass -> floor ->
-- mirror -> camera, a path no bidirectional join can close (each of the floor's neighbours
-- is a specular vertex), so the path tracer and BDPT find it only by a camera path that
-- happens to leave the floor towards the ball and through it to the lamp.
root = gr.node('root')
local wall = gr.material{kd = {0.7, 0.7, 0.7}}
local floor = gr.material{kd = {0.75, 0.7, 0.6}}
local mirror = gr.material{kd = {0, 0, 0}, reflect = 0.95}
local glass = gr.material{kd = {0, 0, 0}, transmit = {1, 1, 1}, ior = 1.5}
local lamp = gr.material{kd = {0, 0, 0}, emission = {1600, 1500, 1280}}

local function box(name, x0, y0, z0, x1, y1, z1, mat)
  local c = gr.cube(name)
  c:scale(x1 - x0, y1 - y0, z1 - z0)
  c:translate(x0, y0, z0)
  c:set_material(mat)
  root:add_child(c)
end

-- The room: x -2..2, y 0..2.5, z -3..3.
box('floor', -2.1, -0.1, -3.1, 2.1, 0, 3.1, floor)
box('ceiling', -2.1, 2.5, -3.1, 2.1, 2.6, 3.1, wall)
box('left', -2.1, 0, -3.1, -2, 2.5, 3.1, wall)
box('right', 2, 0, -3.1, 2.1, 2.5, 3.1, wall)
box('back', -2, 0, -3.1, 2, 2.5, -3, wall)
box('front', -2, 0, 3, 2, 2.5, 3.1, wall)
-- The mirror, on the back wall.
box('mirror', -1.7, 0.15, -3, 1.7, 2.35, -2.97, mirror)

local ball = gr.sphere('ball')
ball:scale(0.5, 0.5, 0.5)
ball:translate(0.1, 0.5, 1.8)
ball:set_material(glass)
root:add_child(ball)

-- The lamp, in a dark shade open only below it: light reaches the ball and the floor, but
-- neither the mirror nor the camera sees the lamp itself.
local l = gr.sphere('lamp')
l:scale(0.04, 0.04, 0.04)
l:translate(-1.4, 1.6, 1.8)
l:set_material(lamp)
root:add_child(l)
local shade = gr.material{kd = {0.05, 0.05, 0.05}}
box('shade_top', -1.56, 1.7, 1.64, -1.24, 1.72, 1.96, shade)
box('shade_w', -1.56, 1.5, 1.64, -1.54, 1.7, 1.96, shade)
box('shade_n', -1.54, 1.5, 1.64, -1.24, 1.7, 1.66, shade)
box('shade_s', -1.54, 1.5, 1.94, -1.24, 1.7, 1.96, shade)
box('shade_bottom', -1.54, 1.5, 1.66, -1.4, 1.52, 1.94, shade)

gr.render(root, 'mirror_caustic.png', 160, 120, {0, 1.3, -1.2}, {0, -0.15, -1}, {0, 1, 0}, 60,
  {0, 0, 0}, {}, {integrator = 'path', spp = 64, max_depth = 10, background = {0, 0, 0}})
