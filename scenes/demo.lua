-- demo.lua: the README's first image. A checkerboard floor of tiles, a mirror sphere
-- reflecting the rest, a smooth vase and torus (OBJ meshes with vn), an icosahedron
-- and a rotated box, lit by a warm key light and a cool fill light.

local tile_a  = gr.material({0.85, 0.82, 0.76}, {0.2, 0.2, 0.2}, 20)
local tile_b  = gr.material({0.20, 0.22, 0.26}, {0.2, 0.2, 0.2}, 20)
local mirror  = gr.material({0.05, 0.05, 0.06}, {0.9, 0.9, 0.9}, 200, 0.85)
local clay    = gr.material({0.78, 0.38, 0.20}, {0.35, 0.3, 0.25}, 30)
local glaze   = gr.material({0.15, 0.35, 0.75}, {0.7, 0.7, 0.7}, 80)
local jade    = gr.material({0.25, 0.65, 0.40}, {0.4, 0.4, 0.4}, 50)
local brass   = gr.material({0.80, 0.62, 0.22}, {0.6, 0.55, 0.4}, 60, {0.25, 0.2, 0.1})

local scene = gr.node('scene')

-- The floor: 14 x 16 tiles of side 1.2, top face at y = 0.
local floor = gr.node('floor')
scene:add_child(floor)
for i = 0, 13 do
  for j = 0, 15 do
    local t = gr.cube('tile_' .. i .. '_' .. j)
    t:scale(1.2, 0.3, 1.2)
    t:translate(-8.4 + 1.2 * i, -0.3, -12 + 1.2 * j)
    t:set_material((i + j) % 2 == 0 and tile_a or tile_b)
    floor:add_child(t)
  end
end

-- The mirror ball, left of centre.
local ball = gr.nh_sphere('mirror_ball', {-1.4, 1.2, -1.6}, 1.2)
ball:set_material(mirror)
scene:add_child(ball)

-- A vase on the right (the mesh is 2 units tall, foot at y = 0).
local vase = gr.mesh('vase', 'meshes/vase.obj')
vase:set_material(clay)
vase:scale(0.9, 0.9, 0.9)
vase:translate(1.9, 0, -2.4)
scene:add_child(vase)

-- A torus leaning on nothing, tilted towards the camera.
local ring = gr.mesh('torus', 'meshes/torus.obj')
ring:set_material(glaze)
ring:scale(0.6, 0.6, 0.6)
ring:rotate('x', 65)
ring:rotate('y', -20)
ring:translate(0.3, 0.62, 0.3)
scene:add_child(ring)

-- A brass box turned about its vertical axis, and a jade icosahedron.
local box = gr.cube('box')
box:set_material(brass)
box:translate(-0.5, 0, -0.5)
box:rotate('y', 35)
box:scale(0.8, 0.8, 0.8)
box:translate(-2.3, 0, 0.3)
scene:add_child(box)

local ico = gr.mesh('ico', 'meshes/ico.obj')
ico:set_material(jade)
ico:scale(0.55, 0.55, 0.55)
ico:translate(2.5, 0.55, -0.1)
scene:add_child(ico)

local key  = gr.light({-6, 9, 6}, {0.85, 0.78, 0.65}, {1, 0, 0})
local fill = gr.light({7, 5, 4}, {0.25, 0.32, 0.45}, {1, 0, 0})

gr.render(scene, 'demo.png', 512, 512,
          {0, 2.5, 8}, {0, -0.2, -1}, {0, 1, 0}, 42,
          {0.25, 0.25, 0.28}, {key, fill},
          {spp = 4})
