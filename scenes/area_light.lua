-- area_light.lua: an emissive rectangle as an area light (gr.material{emission = ...}).
-- A 3 x 1.2 panel hangs above three objects, turned to face down (a gr.rectangle emits
-- along its +y normal, so it is rotated 180 degrees about x). It is the only light: the
-- soft shadows come from sampling it (light_samples = 16 shadow rays a lit point), the
-- bright panel at the top is the camera seeing it, and the mirror ball on the right shows
-- it reflected. Ambient is 0 so that everything lit is lit by the panel.

local panel_m = gr.material{kd = {0, 0, 0}, emission = {6, 5.6, 5}, light_samples = 16}
local floor_m = gr.material({0.8, 0.8, 0.78}, {0, 0, 0}, 1)
local red = gr.material({0.8, 0.25, 0.2}, {0.3, 0.3, 0.3}, 30)
local blue = gr.material({0.25, 0.35, 0.8}, {0.3, 0.3, 0.3}, 30)
local mirror = gr.material({0.05, 0.05, 0.05}, {0.6, 0.6, 0.6}, 80, 0.85)

local scene = gr.node('scene')
local floor = gr.rectangle('floor')
floor:scale(12, 1, 12)
floor:translate(0, 0, -6)
floor:set_material(floor_m)
scene:add_child(floor)

local panel = gr.rectangle('panel')
panel:rotate('x', 180)          -- normal +y becomes -y: the panel shines down
panel:scale(1.5, 1, 0.6)        -- 3 x 1.2 units
panel:translate(0, 3.0, -5.6)
panel:set_material(panel_m)
scene:add_child(panel)

local ball = gr.nh_sphere('ball', {-1.8, 0.8, -6}, 0.8)
ball:set_material(red)
scene:add_child(ball)
local box = gr.cube('box')      -- the unit cube [0, 1]^3
box:translate(-0.5, 0, -0.5)
box:rotate('y', 30)
box:translate(0, 0, -6.6)
box:set_material(blue)
scene:add_child(box)
local mball = gr.nh_sphere('mirror', {1.9, 0.8, -5.6}, 0.8)
mball:set_material(mirror)
scene:add_child(mball)

gr.render(scene, 'area_light.png', 320, 200, {0, 1.5, 2.5}, {0, 0.02, -1}, {0, 1, 0}, 50,
          {0, 0, 0}, {}, {spp = 16})
