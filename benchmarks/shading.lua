-- The Whitted anchor scene (../shared/benchmarks/whitted.lua) dressed with this issue's
-- shading: the same camera, lights and layout of spheres and a box, on a ground slab
-- instead of the huge ground sphere. Refraction: the red ball is clear glass, the blue one
-- absorbing glass. Textures: a checker image on the ground (repeated 40 times), bricks on
-- the box, marble and wood balls, a turbulence ball. Bumps: a brick height map on the
-- ground, a noise bump on the cyan ball, a normal map on the box.
-- (Solid textures are read in the unit sphere's own frame: scales near 1.)
-- benchmarks/shading.py renders it with and without its textures and bumps.

local tex = '../scenes/textures/'
local mat_ground = gr.material({0.9, 0.9, 0.9}, {0.2, 0.2, 0.2}, 10)
local white      = gr.material({1, 1, 1}, {0.5, 0.5, 0.5}, 40)
local glass      = gr.material{kd = {0, 0, 0}, ks = {0.9, 0.9, 0.9}, shininess = 200, transmit = 1, ior = 1.5}
local blue_glass = gr.material{kd = {0, 0, 0}, ks = {0.8, 0.8, 0.8}, shininess = 80, transmit = 1, ior = 1.5,
                               absorption = {0.02, 0.01, 0.002}}
local mat_cyan   = gr.material({0.1, 0.6, 0.7}, {0.5, 0.5, 0.5}, 30)
local mat_mirror = gr.material({0.05, 0.05, 0.05}, {0.9, 0.9, 0.9}, 200, 0.9)

local root = gr.node('root')
local function add(node, mat)
  root:add_child(node)
  node:set_material(mat)
  return node
end

local ground = add(gr.cube('ground'), mat_ground)  -- top face at y = -100, as the anchor's ground
ground:scale(6000, 100, 6000)
ground:translate(-3000, -200, -4000)
ground:set_texture(gr.texture(tex .. 'checker.png', {scale = 40}))
ground:set_bump(gr.texture(tex .. 'bricks_height.png', {scale = 40}), 2)

add(gr.nh_sphere('mirror', {0, 50, -450}, 150), mat_mirror)
add(gr.nh_sphere('red',    {-300, -20, -300}, 80), glass)
add(gr.nh_sphere('green',  {280, 0, -350}, 100), white):set_texture(gr.marble{scale = 1.5})
add(gr.nh_sphere('blue',   {-150, -60, -100}, 40), blue_glass)
add(gr.nh_sphere('yellow', {150, -50, -150}, 50), white):set_texture(gr.wood{})
local cyan = add(gr.nh_sphere('cyan', {380, 150, -800}, 120), mat_cyan)
cyan:set_bump(gr.noise{scale = {40, 20, 1}}, 2)
local box = add(gr.nh_box('box', {-140, -100, -280}, 100), white)
box:set_texture(tex .. 'bricks.png')
box:set_bump(gr.normal_map(tex .. 'bricks_normal.png'))

gr.render(root, 'shading.png', 512, 512,
          {0, 150, 800}, {0, -150, -1200}, {0, 1, 0}, 50,
          {0.2, 0.2, 0.2}, {gr.light({-400, 600, 400}, {0.9, 0.9, 0.9}, {1, 0, 0}),
                            gr.light({500, 300, 200}, {0.6, 0.5, 0.3}, {1, 0, 0})},
          {max_depth = 5})
