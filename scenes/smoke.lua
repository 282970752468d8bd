-- smoke.lua: a plume of smoke, path traced (issue 17 item 4, docs/media.md). Its density
-- is a grid file, scenes/grids/smoke.nrrd (made by scenes/grids/make_smoke.py: 40 x 64 x
-- 40 bytes), which fills the bounding box of an invisible box (an index-matched boundary):
-- density 255 is sigma_s = 20 per unit. The path tracer samples it by delta tracking
-- against a coarse majorant grid and dims its light samples by ratio tracking, so the
-- render converges to the exact image; a warm lamp and a blue sky light it.

local root = gr.node('root')

local floor = gr.rectangle('floor')
floor:scale(8, 1, 8)
floor:set_material(gr.material{kd = {0.6, 0.58, 0.55}})
root:add_child(floor)

local box = gr.cube('smoke-box')
box:translate(-0.5, 0, -0.5)
box:scale(1.25, 2, 1.25)
box:translate(0, 0.02, 0)            -- clear of the floor (no shared face)
box:set_material(gr.material{kd = {0, 0, 0}, transmit = 1, ior = 1})
box:set_medium(gr.medium{sigma_a = 2 / 255, sigma_s = 20 / 255, g = 0.3, density = 'grids/smoke.nrrd'})
root:add_child(box)

local lamp = gr.light({2.5, 4, 2}, {30, 26, 20}, {0, 0, 1})

gr.render(root, 'smoke.png', 320, 320,
          {0, 1.1, 4.2}, {0, -0.05, -1}, {0, 1, 0}, 42,
          {0, 0, 0}, {lamp},
          {integrator = 'path', spp = 64, max_depth = 12, background = {top = {0.35, 0.45, 0.7},
           bottom = {0.1, 0.1, 0.12}}})
