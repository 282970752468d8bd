-- Benchmark scene: a forest of 1,200 instances of one 'tree' subtree (classic gr API only).
-- The tree is built once: a trunk (a scaled unit cube) and a two-sphere canopy, 3 primitives.
-- It is then added under 1,200 parent nodes, each with its own translate / rotate / scale,
-- so the scene flattens to 1,200 x 3 = 3,600 primitive instances plus one ground box.
-- benchmarks/run.py renders it at 512x384 and times the whole `rt` process (target < 1 s).

local bark   = gr.material({0.45, 0.30, 0.15}, {0.10, 0.10, 0.10}, 10)
local leaves = gr.material({0.20, 0.55, 0.18}, {0.20, 0.30, 0.20}, 20)
local dark   = gr.material({0.12, 0.40, 0.14}, {0.10, 0.20, 0.10}, 15)
local grass  = gr.material({0.35, 0.45, 0.25}, {0.00, 0.00, 0.00}, 1)

-- One tree, base at the origin, about 3 units tall.
local tree = gr.node('tree')

local trunk = gr.cube('trunk')               -- unit cube (0,0,0)-(1,1,1)
trunk:translate(-0.5, 0, -0.5)               -- centre it on the y axis
trunk:scale(0.3, 1.6, 0.3)
trunk:set_material(bark)
tree:add_child(trunk)

local crown = gr.sphere('crown')             -- unit sphere
crown:scale(0.9, 0.8, 0.9)
crown:translate(0, 1.9, 0)
crown:set_material(leaves)
tree:add_child(crown)

local top = gr.nh_sphere('top', {0, 2.6, 0}, 0.55)
top:set_material(dark)
tree:add_child(top)

local root = gr.node('root')

local ground = gr.nh_box('ground', {-1, -1, -1}, 2)
ground:scale(60, 0.5, 60)
ground:translate(0, -0.5, -20)
ground:set_material(grass)
root:add_child(ground)

-- 40 x 30 grid of trees, jittered deterministically (no math.random: same scene every run).
local cols, rows = 40, 30
local n = 0
for j = 0, rows - 1 do
  for i = 0, cols - 1 do
    n = n + 1
    local jx = math.sin(n * 12.9898) * 0.6
    local jz = math.cos(n * 78.233) * 0.6
    local s = 0.75 + 0.35 * (0.5 + 0.5 * math.sin(n * 3.7))
    local p = gr.node('tree_' .. n)
    p:scale(s, s * (0.9 + 0.2 * math.cos(n * 1.3)), s)
    p:rotate('Y', (n * 37) % 360)
    p:translate((i - (cols - 1) / 2) * 2.2 + jx, 0, -j * 2.2 + jz)
    p:add_child(tree)
    root:add_child(p)
  end
end

local sun  = gr.light({-30, 60, 40}, {0.8, 0.8, 0.75}, {1, 0, 0})
local fill = gr.light({40, 30, 20}, {0.25, 0.25, 0.3}, {1, 0, 0})

gr.render(root, 'instanced_1200.png', 512, 384,
          {0, 22, 22}, {0, -0.55, -1}, {0, 1, 0}, 50,
          {0.25, 0.25, 0.25}, {sun, fill})
