-- bumps.lua: bump and normal maps (n:set_bump). Left: a brick wall whose flat face is
-- given relief by a height map (textures/bricks_height.png, strength 0.03 units); its
-- colour comes from the matching brick texture. Middle: two plain spheres, the right one
-- bumped by Perlin turbulence (gr.noise, read in texture space). Right: a lathed vase with
-- a tangent-space normal map (gr.normal_map) from its `vt` coordinates, and a ball of
-- hammered glass: a noise bump on a refracting surface.

local root = gr.node('root')
local clay = gr.material{kd = {0.8, 0.55, 0.4}, ks = {0.4, 0.4, 0.4}, shininess = 40}
local porcelain = gr.material{kd = {0.85, 0.85, 0.9}, ks = {0.6, 0.6, 0.6}, shininess = 80}
local glass = gr.material{kd = {0, 0, 0}, ks = {0.9, 0.9, 0.9}, shininess = 200, transmit = 1, ior = 1.5}

local floor = gr.cube('floor')
floor:scale(24, 1, 24)
floor:translate(-12, -2, -16)
floor:set_material(gr.material{kd = {0.6, 0.6, 0.6}})
floor:set_texture(gr.checker{a = {0.9, 0.9, 0.85}, b = {0.3, 0.35, 0.4}, space = 'world'})
root:add_child(floor)

local wall = gr.cube('wall')
wall:scale(3, 3, 0.2)
wall:rotate('y', 30)
wall:translate(-4.2, -1, -3)
wall:set_material(gr.material{kd = {1, 1, 1}, ks = {0.1, 0.1, 0.1}, shininess = 10})
wall:set_texture('textures/bricks.png')
wall:set_bump('textures/bricks_height.png', 0.03)
root:add_child(wall)

local plain = gr.nh_sphere('plain', {-0.9, -0.25, -1}, 0.75)
plain:set_material(clay)
root:add_child(plain)
local bumpy = gr.nh_sphere('bumpy', {0.8, -0.25, -1}, 0.75)
bumpy:set_material(clay)
bumpy:set_bump(gr.noise{scale = {40, 20, 1}, octaves = 3}, 0.02)
root:add_child(bumpy)

local vase = gr.mesh('vase', 'meshes/vase.obj')
vase:translate(2.8, -1, -2.6)
vase:set_material(porcelain)
vase:set_bump(gr.normal_map('textures/bricks_normal.png', {scale = {3, 2}}))
root:add_child(vase)

local hammered = gr.nh_sphere('hammered_glass', {2.3, -0.4, 0.6}, 0.6)
hammered:set_material(glass)
hammered:set_bump(gr.noise{scale = {16, 8, 1}, octaves = 2}, 0.01)
root:add_child(hammered)

gr.render(root, 'bumps.png', 480, 270,
          {0, 1.8, 6}, {0, -0.3, -1}, {0, 1, 0}, 42,
          {0.25, 0.25, 0.25}, {gr.light({-2, 6, 5}, {0.8, 0.8, 0.8}, {1, 0, 0}),
                               gr.light({6, 3, 3}, {0.35, 0.35, 0.35}, {1, 0, 0})},
          {max_depth = 6})
