-- Procedural modelling (course notes 27) with the Lua modules rt ships: a fractal mountain
-- range (rt.terrain), L-system trees on its slopes (rt.lsystem), a particle fountain
-- (rt.particles) and split-grammar houses (rt.buildings). Everything is drawn from seeds,
-- so the scene is the same every run.
local terrain = require 'rt.terrain'
local lsystem = require 'rt.lsystem'
local particles = require 'rt.particles'
local buildings = require 'rt.buildings'
local random = require 'rt.random'

local root = gr.node('root')

-- the mountains, and a flat valley floor in front of them
local grass = gr.material({0.35, 0.45, 0.25}, {0.05, 0.05, 0.05}, 5)
local land, height = terrain.fractal{size = 100, levels = 7, roughness = 0.55, height = 26, seed = 11, material = grass}
land:translate(0, -4, -55)
root:add_child(land)
local valley = gr.cube('valley')
valley:translate(-0.5, -1, -0.5)
valley:scale(80, 1, 40)
valley:translate(0, 0, 8)
valley:set_material(gr.material({0.4, 0.5, 0.3}, {0, 0, 0}, 1))
root:add_child(valley)

-- trees: ABOP's figure 1.25 branching, leaves instanced from one node
local bark = gr.material({0.4, 0.27, 0.15}, {0.05, 0.05, 0.05}, 5)
local leaf = gr.sphere('leaf')
leaf:scale(0.5, 1, 0.15)
leaf:translate(0, 1, 0)
leaf:set_material(gr.material({0.15, 0.5, 0.15}, {0.1, 0.1, 0.1}, 10))
local rules = {A = '[&FL!A]/////[&FL!A]///////[&FL!A]', F = 'S/////F', S = 'FL'}
local shape = lsystem.expand('A', rules, 5)
local tree = lsystem.turtle(shape, {angle = 22.5, step = 0.35, radius = 0.08, shrink = 0.75,
                                    material = bark, leaf = leaf, name = 'tree'})
local rng = random.new(4)
for i = 1, 14 do
  local x, z = rng:range(-26, 26), rng:range(-6, 8)
  local t = gr.node('tree' .. i)
  local s = rng:range(1.4, 2.2)
  t:scale(s, s, s)
  t:rotate('y', rng:range(0, 360))
  t:translate(x, 0, z)
  t:add_child(tree)
  root:add_child(t)
end

-- a fountain in the middle of the valley: a basin and its water
local stone = gr.material({0.6, 0.6, 0.62}, {0.2, 0.2, 0.2}, 20)
local basin = gr.cylinder('basin')
basin:scale(1.6, 0.25, 1.6)
basin:translate(0, 0.25, 12)
basin:set_material(stone)
root:add_child(basin)
local water = gr.material({0.55, 0.7, 0.95}, {0.6, 0.6, 0.6}, 60)
local fountain = particles.system{emitter = {0, 0.5, 12}, radius = 0.1, rate = 500, lifetime = 1.4,
                                  velocity = {0, 6.5, 0}, spread = 14, jitter = 0.08, size = 0.05,
                                  ground = 0.5, seed = 2, material = water}
root:add_child(fountain:at(5))

-- two houses behind the fountain
for i, spec in ipairs({{x = -22, floors = 2, seed = 1}, {x = 14, floors = 3, seed = 2}}) do
  local house = buildings.building{width = 7, depth = 5, floors = spec.floors, floor_height = 2.6,
                                   tile_width = 2.2, origin = {spec.x, 0, -4}, seed = spec.seed, name = 'house' .. i}
  root:add_child(house)
end

gr.render(root, 'procedural.png', 512, 288, {0, 9, 34}, {0, -1.5, -30}, {0, 1, 0}, 50,
          {0.35, 0.35, 0.4}, {gr.light({-40, 60, 50}, {0.85, 0.82, 0.75}, {1, 0, 0})})
