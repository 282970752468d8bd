-- emitters.lua: emissive materials on other shapes. An orange glowing sphere (sampled by
-- the cone it fills) and a blue glowing icosahedron mesh (one light over its 20
-- triangles, sampled by area) either side of a grey cube, with no other light and no
-- ambient: the floor's two coloured pools, the cube's shadow between them, and the
-- cube's front face dark (both lights lie behind its plane).

local floor = gr.rectangle('floor')
floor:scale(10, 1, 10)
floor:set_material(gr.material({0.8, 0.8, 0.8}, {0, 0, 0}, 1))
local root = gr.node('root')
root:add_child(floor)

local bulb = gr.nh_sphere('bulb', {-1.5, 1.2, 0}, 0.4)
bulb:set_material(gr.material{kd = {0, 0, 0}, emission = {4, 2, 1}, light_samples = 16})
root:add_child(bulb)

local gem = gr.mesh('gem', 'meshes/ico.obj')
gem:scale(0.5, 0.5, 0.5)
gem:translate(1.5, 1.2, 0)
gem:set_material(gr.material{kd = {0, 0, 0}, emission = {1, 2, 4}, light_samples = 16})
root:add_child(gem)

local cube = gr.cube('cube')
cube:translate(-0.5, 0, -0.5)
cube:set_material(gr.material({0.8, 0.8, 0.8}, {0, 0, 0}, 1))
root:add_child(cube)

gr.render(root, 'emitters.png', 320, 200, {0, 3, 6}, {0, -0.45, -1}, {0, 1, 0}, 45, {0, 0, 0}, {}, {spp = 16})
