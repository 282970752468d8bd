-- instancing.lua: one small tree (a box trunk and a crown of three icosahedra, the one
-- mesh node under three parents) instanced 123 times over a grid, each copy under its
-- own transform node with a different turn and size, around a clearing where a gem mesh
-- is instanced 80 times on a rising helix. Over 200 nodes in all, made by loops; the
-- scene has 123 trunks, 369 icosahedra and 80 gems.

local bark  = gr.material({0.40, 0.26, 0.14}, {0.1, 0.1, 0.1}, 10)
local leaf  = gr.material({0.22, 0.52, 0.20}, {0.15, 0.2, 0.15}, 20)
local soil  = gr.material({0.55, 0.50, 0.38}, {0.0, 0.0, 0.0}, 1)
local gems  = {
  gr.material({0.80, 0.10, 0.20}, {0.9, 0.9, 0.9}, 150),
  gr.material({0.10, 0.30, 0.85}, {0.9, 0.9, 0.9}, 150),
  gr.material({0.85, 0.75, 0.10}, {0.9, 0.9, 0.9}, 150),
}

-- A deterministic pseudo-random number in [0, 1) from two integers (no math.random, so
-- every run and every Lua build places the trees identically).
local function hash(i, j)
  local x = math.sin(i * 12.9898 + j * 78.233) * 43758.5453
  return x - math.floor(x)
end

local root = gr.node('root')

local ground = gr.cube('ground')
ground:translate(-0.5, -1, -0.5)
ground:scale(30, 0.1, 30)
ground:set_material(soil)
root:add_child(ground)

-- The tree, built once. Its origin is the foot of the trunk.
local tree = gr.node('tree')
local trunk = gr.cube('trunk')
trunk:translate(-0.5, 0, -0.5)
trunk:scale(0.18, 1.0, 0.18)
trunk:set_material(bark)
tree:add_child(trunk)
local crown_ball = gr.mesh('crown_ball', 'meshes/ico.obj')
crown_ball:set_material(leaf)
local crown_spots = {
  {0.00, 1.45, 0.00, 0.55},
  {0.28, 1.10, 0.10, 0.40},
  {-0.22, 1.05, -0.15, 0.38},
}
for k, spot in ipairs(crown_spots) do
  local x, y, z, r = table.unpack(spot)
  local holder = gr.node('crown_' .. k)
  holder:scale(r, r * 1.1, r)
  holder:rotate('y', 40 * k)
  holder:translate(x, y, z)
  holder:add_child(crown_ball)        -- the same mesh node under three parents
  tree:add_child(holder)
end

-- The grove: a 13 x 13 grid, leaving a clearing in the middle and a path to it.
for i = -6, 6 do
  for j = -6, 6 do
    if i * i + j * j > 10 and not (j > 0 and i * i <= 1) then
      local place = gr.node('tree_' .. i .. '_' .. j)
      local size = 0.8 + 0.5 * hash(i, j)
      place:scale(size, size * (0.9 + 0.3 * hash(j, i)), size)
      place:rotate('Y', 360 * hash(i + 7, j))
      place:translate(1.3 * i + 0.5 * (hash(i, j + 3) - 0.5), 0,
                      1.3 * j + 0.5 * (hash(i + 5, j) - 0.5))
      place:add_child(tree)           -- the same subtree under every one of them
      root:add_child(place)
    end
  end
end

-- The gem helix in the clearing, five turns. Materials belong to geometry nodes, so there are three
-- gem nodes (one OBJ file, loaded once), one a colour; each is instanced 26 or 27 times.
local gem_nodes = {}
for c, m in ipairs(gems) do
  local g = gr.mesh('gem_' .. c, 'meshes/gem.obj')
  g:set_material(m)
  gem_nodes[c] = g
end
local spiral = gr.node('spiral')
root:add_child(spiral)
for k = 0, 79 do
  local holder = gr.node('gem_' .. k)
  holder:scale(0.2, 0.2, 0.2)
  holder:translate(1.5, 0.25 + 0.04 * k, 0)
  holder:rotate('y', 22.5 * k)
  holder:add_child(gem_nodes[k % 3 + 1])
  spiral:add_child(holder)
end

local sun  = gr.light({-8, 14, 10}, {0.9, 0.85, 0.75}, {1, 0, 0})
local sky  = gr.light({10, 8, -6}, {0.25, 0.3, 0.4}, {1, 0, 0})

gr.render(root, 'instancing.png', 480, 320,
          {0, 6.5, 11}, {0, -0.5, -1}, {0, 1, 0}, 45,
          {0.3, 0.3, 0.3}, {sun, sky})
