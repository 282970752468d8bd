-- Metaballs (gr.blob): balls whose Wyvill fields sum, the surface where the sum equals the
-- threshold. Close balls merge smoothly; a ball of negative strength carves a dimple.
local red = gr.material({0.8, 0.15, 0.1}, {0.6, 0.6, 0.6}, 40)
local blue = gr.material({0.15, 0.3, 0.8}, {0.5, 0.5, 0.5}, 60)
local floor = gr.material({0.7, 0.7, 0.65}, {0, 0, 0}, 1)

local root = gr.node('root')

-- A chain of balls merging into one body.
local chain = gr.blob('chain', {
  {-1.6, 0, 0, 1.0, 1}, {-0.8, 0.35, 0, 1.0, 1}, {0, 0, 0, 1.0, 1},
  {0.8, 0.35, 0, 1.0, 1}, {1.6, 0, 0, 1.0, 1},
}, 0.35)
chain:set_material(red)
chain:translate(-0.6, 1.0, -1.2)
root:add_child(chain)

-- Two balls and a subtracting one: a peanut with a dent on top.
local peanut = gr.blob('peanut', {
  {-0.45, 0, 0, 1.0, 1}, {0.45, 0, 0, 1.0, 1}, {0, 0.75, 0, 0.6, -1.2},
}, 0.3)
peanut:set_material(blue)
peanut:scale(0.9, 0.9, 0.9)
peanut:translate(1.9, 0.75, 1.6)
root:add_child(peanut)

local ground = gr.cube('ground')
ground:set_material(floor)
ground:scale(12, 0.1, 12)
ground:translate(-6, -0.1, -6)
root:add_child(ground)

local lights = {gr.light({4, 8, 6}, {0.9, 0.9, 0.9}, {1, 0, 0}), gr.light({-6, 5, 3}, {0.3, 0.3, 0.4}, {1, 0, 0})}
gr.render(root, 'blob.png', 480, 320, {0, 3.2, 8.5}, {0, -0.35, -1}, {0, 1, 0}, 40, {0.25, 0.25, 0.25}, lights)
