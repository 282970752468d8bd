-- The Utah teapot (Martin Newell, 1975) from its 32 bicubic Bezier patches (teapot.bpt, the
-- classic Newell format), intersected exactly: no facets at any zoom. The data is z up, so
-- the node turns it upright. Beside it, one patch of its own: a saddle.
local pot = gr.patches('teapot', 'teapot.bpt')
pot:rotate('x', -90)
pot:set_material(gr.material({0.8, 0.3, 0.2}, {0.6, 0.6, 0.6}, 60))

local points = {}
for j = 0, 3 do
  for i = 0, 3 do
    local x, z = i - 1.5, j - 1.5
    points[#points + 1] = {x, 0.25 * (x * x - z * z), z}
  end
end
local saddle = gr.bezier_patch('saddle', points)
saddle:scale(0.6, 0.6, 0.6)
saddle:translate(4.2, 0.9, -0.5)
saddle:set_material(gr.material({0.2, 0.5, 0.8}, {0.4, 0.4, 0.4}, 30))

local floor = gr.cube('floor')
floor:translate(-0.5, -1, -0.5)
floor:scale(30, 1, 30)
floor:set_material(gr.material({0.6, 0.6, 0.6}, {0, 0, 0}, 1))

local root = gr.node('root')
root:add_child(pot)
root:add_child(saddle)
root:add_child(floor)
gr.render(root, 'teapot.png', 480, 300, {1.2, 4, 10}, {0, -2.6, -10}, {0, 1, 0}, 40, {0.2, 0.2, 0.2},
          {gr.light({-6, 10, 8}, {0.9, 0.9, 0.9}, {1, 0, 0})})
