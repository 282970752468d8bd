-- textures.lua: image and procedural textures (n:set_texture). A texture multiplies the
-- material's kd. Back row, image textures read at (u, v): bricks on a cube (one copy per
-- face), the same bricks on a sphere (latitude/longitude), a checker image on the lathed
-- vase (its `vt` coordinates) and an HDR EXR image on a panel. Front row, solid
-- procedural textures carved through each object: marble, wood, Perlin turbulence and a
-- 3D checker. The floor repeats the checker image 12 times each way (scale).

local white = gr.material{kd = {1, 1, 1}, ks = {0.15, 0.15, 0.15}, shininess = 20}
local glossy = gr.material{kd = {1, 1, 1}, ks = {0.5, 0.5, 0.5}, shininess = 60}
local root = gr.node('root')

local floor = gr.cube('floor')
floor:scale(24, 1, 24)
floor:translate(-12, -2, -16)
floor:set_material(gr.material{kd = {0.8, 0.8, 0.8}})
floor:set_texture(gr.texture('textures/checker.png', {scale = 12}))
root:add_child(floor)

local bricks = gr.texture('textures/bricks.png')

local box = gr.cube('brick_box')
box:translate(-0.5, 0, -0.5)
box:scale(1.5, 1.5, 1.5)
box:rotate('y', 30)
box:translate(-3.3, -1, -2.5)
box:set_material(white)
box:set_texture(bricks)
root:add_child(box)

local globe = gr.nh_sphere('brick_globe', {-1.1, -0.15, -2.5}, 0.85)
globe:set_material(white)
globe:set_texture(gr.texture('textures/bricks.png', {scale = {4, 2}}))  -- 4 copies round, 2 up
root:add_child(globe)

local vase = gr.mesh('vase', 'meshes/vase.obj')
vase:translate(1.1, -1, -2.5)
vase:set_material(white)
vase:set_texture('textures/checker.png')   -- a file name works as well as gr.texture(...)
root:add_child(vase)

local panel = gr.cube('hdr_panel')
panel:scale(1.6, 1.6, 0.1)
panel:rotate('y', -25)
panel:translate(2.8, -1, -3)
panel:set_material(gr.material{kd = {0.25, 0.25, 0.25}})
panel:set_texture(gr.texture('textures/glow.exr'))
root:add_child(panel)

local solids = {
  {'marble', gr.marble{scale = 1.5}},
  {'wood', gr.wood{rings = 5, turbulence = 0.4}},
  {'turbulence', gr.noise{scale = 3, octaves = 5, a = {0.1, 0.15, 0.4}, b = {1, 0.9, 0.6}}},
  {'checker3d', gr.checker{scale = 3, a = {0.9, 0.2, 0.1}, b = {0.95, 0.95, 0.9}}},
}
for i, s in ipairs(solids) do
  local name, tex = table.unpack(s)
  local ball = gr.nh_sphere(name, {-3.0 + 2 * (i - 1), -0.35, 0.2}, 0.65)
  ball:set_material(glossy)
  ball:set_texture(tex)
  root:add_child(ball)
end

gr.render(root, 'textures.png', 480, 270,
          {0, 2.0, 6.5}, {0, -0.35, -1}, {0, 1, 0}, 42,
          {0.3, 0.3, 0.3}, {gr.light({-3, 7, 5}, {0.8, 0.8, 0.8}, {1, 0, 0}),
                            gr.light({5, 4, 6}, {0.3, 0.3, 0.3}, {1, 0, 0})})
