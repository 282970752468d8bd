-- two_views.lua: one scene, two gr.render calls, two images. A still life on a small
-- table (one leg node instanced at four corners) is rendered from the front, then from
-- straight above with the camera's up pointing down the -z axis. The up vectors are not
-- perpendicular to the view directions; the renderer orthogonalises them.

local wood   = gr.material({0.55, 0.35, 0.18}, {0.3, 0.3, 0.3}, 25)
local cloth  = gr.material({0.80, 0.78, 0.70}, {0.0, 0.0, 0.0}, 1)
local clay   = gr.material({0.30, 0.45, 0.70}, {0.5, 0.5, 0.5}, 60)
local orange = gr.material({0.95, 0.50, 0.10}, {0.4, 0.4, 0.3}, 30)
local ruby   = gr.material({0.75, 0.05, 0.15}, {0.9, 0.9, 0.9}, 200)
local floor_mat = gr.material({0.45, 0.45, 0.48}, {0.0, 0.0, 0.0}, 1)

local root = gr.node('root')

local floor = gr.cube('floor')
floor:translate(-0.5, -1, -0.5)
floor:scale(12, 0.1, 12)
floor:set_material(floor_mat)
root:add_child(floor)

-- The table: top 3 x 2, 1.2 high.
local table_node = gr.node('table')
root:add_child(table_node)
local top = gr.cube('table_top')
top:translate(-0.5, 0, -0.5)
top:scale(3, 0.12, 2)
top:translate(0, 1.08, 0)
top:set_material(wood)
table_node:add_child(top)
local cover = gr.cube('cloth')
cover:translate(-0.5, 0, -0.5)
cover:scale(1.4, 0.01, 2.02)
cover:translate(0.3, 1.2, 0)
cover:set_material(cloth)
table_node:add_child(cover)
local leg = gr.cube('leg')
leg:translate(-0.5, 0, -0.5)
leg:scale(0.12, 1.08, 0.12)
leg:set_material(wood)
for _, corner in ipairs({{-1.35, -0.85}, {1.35, -0.85}, {1.35, 0.85}, {-1.35, 0.85},}) do
  local at = gr.node('leg_at_' .. corner[1] .. '_' .. corner[2])
  at:translate(corner[1], 0, corner[2])
  at:add_child(leg)
  table_node:add_child(at)
end

local vase = gr.mesh('vase', 'meshes/vase.obj')
vase:scale(0.45, 0.45, 0.45)
vase:translate(0.6, 1.21, -0.3)
vase:set_material(clay)
table_node:add_child(vase)

for i = 1, 3 do
  local fruit = gr.nh_sphere('orange_' .. i, {-0.5 + 0.3 * i, 1.36, 0.45 - 0.12 * i}, 0.15)
  fruit:set_material(orange)
  table_node:add_child(fruit)
end

local gem = gr.mesh('gem', 'meshes/gem.obj')
gem:scale(0.25, 0.25, 0.25)
gem:rotate('z', 180)   -- point up: the culet becomes the tip
gem:rotate('x', 10)
gem:translate(-0.8, 1.37, 0.1)   -- table face on the table top (y = 1.2)
gem:set_material(ruby)
table_node:add_child(gem)

local window = gr.light({-4, 6, 5}, {0.9, 0.9, 0.85}, {1, 0, 0})
local bulb   = gr.light({2, 3.5, 1.5}, {0.8, 0.6, 0.4}, {1, 0.1, 0.05})
local lights = {window, bulb}

gr.render(root, 'two_views_front.png', 320, 240,
          {0, 2.4, 5}, {0, -0.25, -1}, {0, 1, 0}, 40,
          {0.2, 0.2, 0.2}, lights)

gr.render(root, 'two_views_top.png', 320, 240,
          {0, 7, 0}, {0, -1, 0}, {0.1, 0.5, -1}, 35,
          {0.2, 0.2, 0.2}, lights)
