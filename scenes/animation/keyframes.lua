-- keyframes.lua: keyframe animation (docs/animation.md, "Keyframes"). A ball flies a
-- Catmull-Rom loop through four posts at constant speed, a die tumbles from key to key
-- (orientations slerped by squad, with ease), and the camera drifts along its own path.
-- The shutter is open for a frame's time centred on each frame (1/48 s either side), so
-- the ball's blur follows the curve.
--   rt scenes/animation/keyframes.lua --frames 1-48 -o keyframes_%04d.png

local white = gr.material({0.85, 0.85, 0.8}, {0.3, 0.3, 0.3}, 30)
local red   = gr.material({0.85, 0.15, 0.1}, {0.6, 0.6, 0.6}, 60)
local blue  = gr.material({0.15, 0.3, 0.8}, {0.4, 0.4, 0.4}, 40)
local grey  = gr.material({0.5, 0.52, 0.5}, {0.05, 0.05, 0.05}, 5)

local scene = gr.node('scene')

local floor = gr.cube('floor')
floor:set_material(grey)
floor:translate(-0.5, -1, -0.5)
floor:scale(12, 0.2, 12)
scene:add_child(floor)

-- four posts the ball's loop goes round
for i, p in ipairs({ {-2.5, -1.5}, {2.5, -1.5}, {2.5, 1.5}, {-2.5, 1.5} }) do
  local post = gr.cylinder('post' .. i)
  post:set_material(white)
  post:scale(0.15, 0.6, 0.15)
  post:translate(p[1], 0.6, p[2])
  scene:add_child(post)
end

-- the ball: a closed loop (the first key again at the end), two seconds round, at constant
-- speed along the curve; it rises over the far side
local ball = gr.sphere('ball')
ball:set_material(red)
ball:scale(0.3, 0.3, 0.3)
ball:keyframes{
  {0.0,  translate = {-3.2, 0.4,  0.0}},
  {0.5,  translate = { 0.0, 0.6, -2.4}},
  {1.0,  translate = { 3.2, 1.4,  0.0}},
  {1.5,  translate = { 0.0, 0.6,  2.4}},
  {2.0,  translate = {-3.2, 0.4,  0.0}},
  interpolation = 'catmull-rom', constant_speed = true,
}
scene:add_child(ball)

-- the die: a unit cube, centred, tumbling a quarter turn a key and easing into each
local die = gr.cube('die')
die:set_material(blue)
die:translate(-0.5, -0.5, -0.5)
die:scale(0.7, 0.7, 0.7)
die:keyframes{
  {0.0, rotate = {axis = {1, 0, 0}, angle = 0},   translate = {0, 0.35, 0}},
  {0.5, rotate = {axis = {1, 0, 0}, angle = 90},  translate = {0, 0.9, 0}},
  {1.0, quat = {0.5, 0.5, 0.5, 0.5},              translate = {0, 0.35, 0}},
  {1.5, rotate = {axis = {0, 0, 1}, angle = 90},  translate = {0, 0.9, 0}},
  {2.0, rotate = {axis = {1, 0, 0}, angle = 0},   translate = {0, 0.35, 0}},
  interpolation = 'catmull-rom', ease = true,
}
scene:add_child(die)

local eye, view, up = gr.camera_path{
  {0.0, eye = {-1.2, 3.4, 6.5}, view = {0.18, -0.45, -1}, up = {0, 1, 0}},
  {1.0, eye = { 1.2, 2.6, 6.2}, view = {-0.18, -0.33, -1}, up = {0, 1, 0}},
  {2.0, eye = {-1.2, 3.4, 6.5}, view = {0.18, -0.45, -1}, up = {0, 1, 0}},
}

gr.render(scene, 'keyframes.png', 320, 200, eye, view, up, 45,
          {0.25, 0.25, 0.28}, {gr.light({-4, 9, 7}, {0.9, 0.85, 0.8}, {1, 0, 0})},
          {spp = 16, shutter = {-1 / 48, 1 / 48}})
