-- primitives.lua: the four classic primitives side by side on a slab floor.
-- gr.sphere and gr.cube placed by transforms (one squashed into an ellipsoid, one
-- stretched into a pillar by a non-uniform scale), gr.nh_sphere and gr.nh_box placed
-- by their arguments, and one sphere left without a material (the default grey).
-- The lights fall off with distance: the red one quickly (c2 > 0), the white one gently.

local stone = gr.material({0.60, 0.58, 0.55}, {0.1, 0.1, 0.1}, 10)
local red   = gr.material({0.80, 0.15, 0.12}, {0.6, 0.6, 0.6}, 60)
local teal  = gr.material({0.10, 0.55, 0.55}, {0.3, 0.3, 0.3}, 25)
local gold  = gr.material({0.85, 0.65, 0.15}, {0.8, 0.8, 0.6}, 120)
local plum  = gr.material({0.45, 0.20, 0.55}, {0.4, 0.4, 0.4}, 40)

local root = gr.node('root')

-- Floor slab: a unit cube stretched flat, its top at y = 0.
local slab = gr.cube('slab')
slab:translate(-0.5, -1, -0.5)
slab:scale(15, 0.25, 12)
slab:translate(0, 0, 0)
slab:set_material(stone)
root:add_child(slab)

-- 1. gr.sphere squashed into an ellipsoid resting on the floor.
local ellipsoid = gr.sphere('ellipsoid')
ellipsoid:scale(1.1, 0.6, 0.8)
ellipsoid:translate(-4.2, 0.6, -1)
ellipsoid:set_material(red)
root:add_child(ellipsoid)

-- 2. gr.cube stretched into a pillar, turned 30 degrees about y.
local pillar = gr.cube('pillar')
pillar:translate(-0.5, 0, -0.5)
pillar:scale(0.8, 3, 0.8)
pillar:rotate('y', 30)
pillar:translate(-1.8, 0, -2.2)
pillar:set_material(teal)
root:add_child(pillar)

-- 3. gr.nh_sphere: centre and radius given directly.
local ball = gr.nh_sphere('ball', {0.4, 1.0, -1.2}, 1.0)
ball:set_material(gold)
root:add_child(ball)

-- 4. gr.nh_box: corner and size given directly, then moved like any node.
local crate = gr.nh_box('crate', {0, 0, 0}, 1.4)
crate:rotate('y', -20)
crate:translate(2.4, 0, -1.6)
crate:set_material(plum)
root:add_child(crate)

-- 5. A sphere with no material: drawn with the renderer's default material.
local plain = gr.nh_sphere('no_material', {4.7, 0.7, -0.8}, 0.7)
root:add_child(plain)

local white = gr.light({-2, 7, 5}, {1.0, 0.95, 0.9}, {1, 0.02, 0.005})
local glow  = gr.light({3.5, 1.8, 1.5}, {2.0, 0.3, 0.2}, {0.5, 0.2, 0.3})

gr.render(root, 'primitives.png', 480, 270,
          {0, 2.8, 11}, {0, -0.17, -1}, {0, 1, 0}, 30,
          {0.2, 0.2, 0.2}, {white, glow})
