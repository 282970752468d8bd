-- glass.lua: refraction (gr.material's table form: transmit, ior, absorption).
-- Left to right: a clear glass ball (ior 1.5) that turns the checkered floor upside
-- down; a ball of glass holding a ball of water (ior 1.33, slightly blue): nested media,
-- the ray going glass -> water -> glass -> air; a block of green glass whose colour
-- deepens with the distance travelled inside it (Beer-Lambert absorption, per unit);
-- and a diamond-cut gem (ior 2.4) that sparkles by total internal reflection.
-- Transparent things cast tinted, unfocused shadows.

local glass = gr.material{kd = {0, 0, 0}, ks = {0.9, 0.9, 0.9}, shininess = 200, transmit = 1, ior = 1.5}
local water = gr.material{kd = {0, 0, 0}, ks = {0.5, 0.5, 0.5}, shininess = 100, transmit = 1, ior = 1.33,
                          absorption = {0.6, 0.25, 0.05}}
local green = gr.material{kd = {0, 0, 0}, ks = {0.8, 0.8, 0.8}, shininess = 150, transmit = 1, ior = 1.5,
                          absorption = {1.2, 0.15, 0.9}}
local diamond = gr.material{kd = {0, 0, 0}, ks = {1, 1, 1}, shininess = 300, transmit = {1, 0.95, 0.9},
                            ior = 2.4}
local white = gr.material{kd = {0.9, 0.9, 0.9}, ks = {0.1, 0.1, 0.1}, shininess = 10}

local root = gr.node('root')

-- Floor and back wall: world-space checkers (cells 1 unit wide).
local floor = gr.cube('floor')
floor:scale(30, 1, 30)
floor:translate(-15, -2, -20)
floor:set_material(white)
floor:set_texture(gr.checker{a = {0.9, 0.9, 0.85}, b = {0.2, 0.25, 0.35}, space = 'world'})
root:add_child(floor)
local wall = gr.cube('wall')
wall:scale(30, 12, 1)
wall:translate(-15, -1, -8.5)  -- front face z = -7.5: mid-cell, not on a cell boundary
wall:set_material(gr.material{kd = {0.7, 0.7, 0.7}})
wall:set_texture(gr.checker{a = {0.8, 0.45, 0.2}, b = {0.9, 0.85, 0.75}, scale = 0.5, space = 'world'})
root:add_child(wall)

local ball = gr.nh_sphere('glass_ball', {-3.3, 0, 0}, 1)
ball:set_material(glass)
root:add_child(ball)

local outer = gr.nh_sphere('glass_shell', {-1.0, 0, -0.5}, 1)
outer:set_material(glass)
root:add_child(outer)
local inner = gr.nh_sphere('water_core', {-1.0, 0, -0.5}, 0.7)
inner:set_material(water)
root:add_child(inner)

local block = gr.cube('green_block')
block:translate(-0.5, 0, -0.5)
block:scale(1.6, 1.4, 1.6)
block:rotate('y', 35)
block:translate(1.3, -0.99, 0)  -- just clear of the floor: no coincident faces
block:set_material(green)
root:add_child(block)

local gem = gr.mesh('gem', 'meshes/gem.obj')
gem:scale(0.9, 0.9, 0.9)
gem:rotate('x', 180)
gem:translate(3.5, -0.1, 0.2)
gem:set_material(diamond)
root:add_child(gem)

gr.render(root, 'glass.png', 480, 270,
          {0, 2.2, 8}, {0, -0.28, -1}, {0, 1, 0}, 40,
          {0.25, 0.25, 0.25}, {gr.light({-4, 8, 6}, {0.9, 0.9, 0.9}, {1, 0, 0}),
                               gr.light({6, 5, 4}, {0.4, 0.4, 0.45}, {1, 0, 0})},
          {max_depth = 8})
