-- spin.lua: an animation. A glazed torus (an OBJ mesh) turns once about its vertical axis
-- over the whole animation, and a red ball bounces beside it twice a second.
--   rt scenes/animation/spin.lua --frames 1-48 -o spin_%04d.png
-- The script reads three globals rt sets for each frame (docs/animation.md):
--   frame   the frame number (1 without --frames)
--   frames  how many frames the animation has (1 without --frames)
--   time    seconds since the first frame: (frame - 1) / fps (fps 24 unless --fps)

local turn = 360 * (frame - 1) / frames            -- one full turn over the animation
local height = math.abs(math.sin(math.pi * 2 * time))   -- two bounces a second

local glaze = gr.material({0.15, 0.35, 0.75}, {0.7, 0.7, 0.7}, 80)
local red   = gr.material({0.80, 0.12, 0.10}, {0.5, 0.5, 0.5}, 40)
local grey  = gr.material({0.55, 0.55, 0.52}, {0.1, 0.1, 0.1}, 10)

local scene = gr.node('scene')

local floor = gr.cube('floor')
floor:set_material(grey)
floor:translate(-0.5, -1, -0.5)
floor:scale(10, 0.2, 10)
scene:add_child(floor)

local ring = gr.mesh('torus', '../meshes/torus.obj')
ring:set_material(glaze)
ring:rotate('x', 70)
ring:rotate('y', turn)
ring:translate(-0.6, 1.05, 0)
scene:add_child(ring)

local ball = gr.sphere('ball')
ball:set_material(red)
ball:scale(0.45, 0.45, 0.45)
ball:translate(1.7, 0.45 + 1.2 * height, 0.4)
scene:add_child(ball)

gr.render(scene, 'spin.png', 320, 240,
          {0, 2.2, 7}, {0, -0.25, -1}, {0, 1, 0}, 45,
          {0.25, 0.25, 0.28}, {gr.light({-4, 8, 6}, {0.9, 0.85, 0.75}, {1, 0, 0})})
