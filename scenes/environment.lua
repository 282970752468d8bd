-- environment.lua: a latitude-longitude environment image as the background (envs/sky.exr,
-- made by envs/make_sky.py: sky, a sun of radiance 40, a checkered ground), seen directly
-- and in three mirror balls, with a point light where the sun is. The PNG goes through the
-- filmic tone curve, which keeps the sun's reflections from clipping flat.

local chrome = gr.material({0.02, 0.02, 0.02}, {0.8, 0.8, 0.8}, 300, 0.9)
local gold   = gr.material({0.35, 0.25, 0.05}, {0.8, 0.7, 0.4}, 120, {0.75, 0.55, 0.2})
local paint  = gr.material({0.7, 0.15, 0.12}, {0.5, 0.5, 0.5}, 60, 0.15)

local scene = gr.node('scene')
local balls = {{-2.3, chrome, 1.0}, {0, gold, 1.1}, {2.3, paint, 1.0}}
for i, b in ipairs(balls) do
  local s = gr.nh_sphere('ball' .. i, {b[1], 0, -6}, b[3])
  s:set_material(b[2])
  scene:add_child(s)
end

gr.render(scene, 'environment.png', 480, 240, {0, 0.6, 0}, {0, -0.1, -1}, {0, 1, 0}, 45,
          {0.3, 0.35, 0.45},
          {gr.light({50, 55, -67}, {1.0, 0.95, 0.85}, {1, 0, 0})},
          {spp = 16, background = 'envs/sky.exr', tonemap = 'filmic'})
