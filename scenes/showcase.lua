-- showcase.lua: modelling and surface detail together. A biconvex glass lens (the
-- intersection of two spheres) stands over a brick floor that is textured and
-- bump-mapped (height map); through the lens the bricks are magnified and flipped.
-- Around it: a marble torus, a copper cylinder with a Perlin-noise bump, a cone, a
-- wooden cube drilled through by a cylinder (CSG difference), and a water-filled glass bowl
-- (a hemisphere shell: sphere minus sphere minus half-space). Two lights, hard shadows,
-- shadows through glass tinted.

local glass  = gr.material{kd = {0, 0, 0}, ks = {0.9, 0.9, 0.9}, shininess = 250, transmit = 1, ior = 1.5}
local water  = gr.material{kd = {0, 0, 0}, ks = {0.4, 0.4, 0.4}, shininess = 100, transmit = 1, ior = 1.33,
                           absorption = {0.5, 0.2, 0.05}}
local white  = gr.material{kd = {0.9, 0.9, 0.9}, ks = {0.25, 0.25, 0.25}, shininess = 40}
local copper = gr.material{kd = {0.75, 0.4, 0.25}, ks = {0.7, 0.5, 0.4}, shininess = 80, reflect = 0.15}
local plum   = gr.material{kd = {0.45, 0.2, 0.55}, ks = {0.5, 0.5, 0.5}, shininess = 60}

local root = gr.node('root')

-- The floor: one large rectangle, bricks repeated 6 x 6, bumped by the bricks' height map.
local floor = gr.rectangle('floor')
floor:scale(9, 1, 9)
floor:translate(0, -1, -3)
floor:set_material(white)
floor:set_texture(gr.texture('textures/bricks.png', {scale = 6}))
floor:set_bump(gr.texture('textures/bricks_height.png', {scale = 6}), 0.03)
root:add_child(floor)

-- The lens: two spheres of radius 1.6, centres 2.8 apart: 0.4 thick, radius 0.77,
-- tilted back like a magnifying glass held over the floor.
local front = gr.nh_sphere('front', {0, 0, -1.4}, 1.6)
local back = gr.nh_sphere('back', {0, 0, 1.4}, 1.6)
local lens = gr.intersection('lens', front, back)
lens:set_material(glass)
lens:rotate('x', -40)
lens:translate(0.2, -0.05, 1.3)
root:add_child(lens)

local ring = gr.torus('ring', 0.3)
ring:set_material(white)
ring:set_texture(gr.marble{scale = 2, a = {0.95, 0.95, 0.92}, b = {0.25, 0.3, 0.4}})
ring:rotate('x', 70)
ring:scale(0.8, 0.8, 0.8)
ring:translate(-3.2, 0.1, -1.5)
root:add_child(ring)

local log = gr.cylinder('log')
log:set_material(copper)
log:set_bump(gr.noise{scale = 6, octaves = 3}, 0.01)
log:scale(0.55, 0.9, 0.55)
log:translate(3.1, -0.1, -1.8)
root:add_child(log)

local cone = gr.cone('cone')
cone:set_material(plum)
cone:scale(0.6, 0.8, 0.6)
cone:translate(-1.2, -0.2, -3.6)
root:add_child(cone)

-- A copper block with a hole drilled through it.
local block = gr.cube('block')
block:translate(-0.5, -0.5, -0.5)
block:set_material(white)
block:set_texture(gr.wood{rings = 5, turbulence = 0.35})
local drill = gr.cylinder('drill')
drill:scale(0.28, 1, 0.28)
drill:rotate('x', 90)
drill:set_material(white)
local drilled = gr.difference('drilled', block, drill)
drilled:scale(1.2, 1.2, 1.2)
drilled:rotate('y', 30)
drilled:translate(1.3, -0.4, -2.6)
root:add_child(drilled)

-- A glass bowl of water: a hemispherical shell (outer sphere minus inner sphere, cut by a
-- half-space) with a water hemisphere inside it.
local outer = gr.sphere('outer')
local inner = gr.sphere('inner')
inner:scale(0.9, 0.9, 0.9)
local above = gr.plane('above')   -- the half-space y <= 0 ...
above:rotate('z', 180)            -- ... turned over: y >= 0, removed below
local shell = gr.difference('shell', gr.difference(outer, inner), above)
shell:set_material(glass)
local pool = gr.difference('pool', gr.sphere('water'), above)
pool:scale(0.88, 0.88, 0.88)
pool:set_material(water)
local bowl = gr.node('bowl')
bowl:add_child(shell)
bowl:add_child(pool)
bowl:scale(0.7, 0.7, 0.7)
bowl:translate(-1.9, -0.3, 0.9)
root:add_child(bowl)

gr.render(root, 'showcase.png', 640, 360,
          {0, 1.6, 7}, {0, -0.3, -1}, {0, 1, 0}, 45,
          {0.25, 0.25, 0.25}, {gr.light({-5, 7, 6}, {0.85, 0.85, 0.8}, {1, 0, 0}),
                               gr.light({6, 5, 3}, {0.35, 0.35, 0.4}, {1, 0, 0})},
          {max_depth = 8, spp = 4})
