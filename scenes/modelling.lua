-- The modelling chapter's surfaces together (course notes 27 and 29): a terrain from
-- rt.terrain under an L-system tree, the Utah teapot's Bezier patches, a blob figure on
-- segment skeletons, a gyroid sampled from a Lua function and cut by a sphere (CSG), a
-- split-grammar house, a Catmull-Clark ring (the limit of a 16-quad control mesh) and a
-- keyframed gem that bobs over the ground (drawn at the frame's time; `--frames` moves it).
local terrain = require 'rt.terrain'
local lsystem = require 'rt.lsystem'
local buildings = require 'rt.buildings'

local root = gr.node('root')

local land, height = terrain.fractal{size = 40, levels = 6, roughness = 0.5, height = 2, seed = 8,
                                     material = gr.material({0.45, 0.55, 0.3}, {0.05, 0.05, 0.05}, 5)}
land:translate(0, -0.6, -24)   -- hills behind the flat ground
root:add_child(land)

-- a tree on the hill behind
local leaf = gr.sphere('leaf')
leaf:scale(0.5, 1, 0.15)
leaf:translate(0, 1, 0)
leaf:set_material(gr.material({0.15, 0.5, 0.15}, {0.1, 0.1, 0.1}, 10))
local shape = lsystem.expand('A', {A = '[&FL!A]/////[&FL!A]///////[&FL!A]', F = 'S/////F', S = 'FL'}, 5)
local tree = lsystem.turtle(shape, {angle = 22.5, step = 0.3, radius = 0.07, shrink = 0.75, leaf = leaf,
                                    material = gr.material({0.4, 0.27, 0.15}, {0.05, 0.05, 0.05}, 5)})
local tx, tz = 4.5, -8
tree:scale(1.6, 1.6, 1.6)
tree:translate(tx, height(tx, tz + 24) - 0.6, tz)
root:add_child(tree)

-- the teapot, upright
local pot = gr.patches('teapot', 'teapot.bpt')
pot:rotate('x', -90)
pot:scale(0.6, 0.6, 0.6)
pot:translate(-2.6, 0, 0.5)
pot:set_material(gr.material({0.8, 0.3, 0.2}, {0.6, 0.6, 0.6}, 60))
root:add_child(pot)

-- a blob figure waving
local function limb(a, b, r) return {segment = {a, b}, radius = r, strength = 1} end
local figure = gr.blob('figure', {
  limb({0, 0.2, 0}, {0, 1.3, 0}, 0.55), limb({0, 0.2, 0}, {-0.45, -1.1, 0}, 0.45),
  limb({0, 0.2, 0}, {0.45, -1.1, 0}, 0.45), limb({0, 1.1, 0}, {-1.0, 0.5, 0.2}, 0.4),
  limb({0, 1.1, 0}, {1.0, 1.7, 0.2}, 0.4), {0, 1.85, 0, 0.6, 1}}, 0.3)
figure:scale(0.55, 0.55, 0.55)
figure:translate(0.4, 0.75, 0.8)
figure:set_material(gr.material({0.3, 0.6, 0.8}, {0.5, 0.5, 0.5}, 40))
root:add_child(figure)

-- a gyroid, as a Lua function, inside a ball
local gyroid = gr.implicit('gyroid', function(x, y, z)
  return math.sin(5 * x) * math.cos(5 * y) + math.sin(5 * y) * math.cos(5 * z) + math.sin(5 * z) * math.cos(5 * x)
end, {bounds = {{-1, -1, -1}, {1, 1, 1}}, resolution = 48})
local ball = gr.sphere('ball')
local cut = gr.intersection('cut', gyroid, ball)
cut:scale(0.8, 0.8, 0.8)
cut:translate(2.8, 0.8, 0.6)
cut:set_material(gr.material({0.85, 0.7, 0.3}, {0.5, 0.5, 0.5}, 50))
root:add_child(cut)

-- a house at the back
root:add_child(buildings.building{width = 4, depth = 3, floors = 2, floor_height = 1.4, tile_width = 1.3,
                                  origin = {-6.5, 0, -3.5}, seed = 3, name = 'house'})

-- a ring of 16 quads, subdivided to its Catmull-Clark limit, lying in front
local ring = gr.mesh('ring', 'meshes/ring.obj', {subdivide = 'catmull-clark', level = 3})
ring:set_material(gr.material({0.8, 0.45, 0.25}, {0.6, 0.5, 0.4}, 60))
ring:rotate('y', 20)
ring:scale(1.1, 1.1, 1.1)
ring:translate(-0.9, 0.27, 2.6)
root:add_child(ring)

-- a Loop-subdivided icosahedron, keyframed: it bobs up and down once a second
local gem = gr.mesh('gem', 'meshes/ico.obj', {subdivide = 'loop', level = 3})
gem:set_material(gr.material({0.15, 0.55, 0.55}, {0.5, 0.5, 0.5}, 50))
gem:scale(0.5, 0.5, 0.5)
gem:keyframes{{0, translate = {1.4, 0.9, 2.6}}, {0.5, translate = {1.4, 1.5, 2.6}},
              {1, translate = {1.4, 0.9, 2.6}}, interpolation = 'catmull-rom', ease = true}
root:add_child(gem)

-- the ground in front
local ground = gr.cube('ground')
ground:translate(-0.5, -1, -0.5)
ground:scale(40, 1, 16)
ground:translate(0, 0, 4)
ground:set_material(gr.material({0.55, 0.55, 0.5}, {0, 0, 0}, 1))
root:add_child(ground)

gr.render(root, 'modelling.png', 640, 360, {0, 3.2, 9}, {0, -1.8, -9}, {0, 1, 0}, 50, {0.3, 0.3, 0.35},
          {gr.light({-10, 14, 12}, {0.85, 0.82, 0.78}, {1, 0, 0})})
