-- csg.lua: the three CSG operations and a nested tree with a mesh operand.
-- Left: the union of a sphere and a cylinder. Middle: a cube minus a sphere (the
-- subtracted surface keeps the sphere's gold). Right: the intersection of a sphere and a
-- cube (each surface keeps its operand's colour). Front: a nested tree,
-- (icosahedron mesh - cylinder) - cylinder, a dice-like gem drilled through twice.

local floor_m = gr.material({0.55, 0.55, 0.52}, {0.05, 0.05, 0.05}, 5)
local red     = gr.material({0.80, 0.18, 0.14}, {0.6, 0.6, 0.6}, 60)
local blue    = gr.material({0.18, 0.32, 0.80}, {0.5, 0.5, 0.5}, 40)
local gold    = gr.material({0.85, 0.65, 0.15}, {0.8, 0.8, 0.6}, 90)
local green   = gr.material({0.20, 0.65, 0.30}, {0.4, 0.4, 0.4}, 30)
local plum    = gr.material({0.50, 0.22, 0.60}, {0.4, 0.4, 0.4}, 40)

local root = gr.node('root')
local floor = gr.plane('floor')
floor:translate(0, -1, 0)
floor:set_material(floor_m)
root:add_child(floor)

-- Union: a sphere with a rod through it.
local ball = gr.sphere('ball')
ball:scale(0.8, 0.8, 0.8)
ball:set_material(red)
local rod = gr.cylinder('rod')
rod:scale(0.3, 1, 0.3)
rod:rotate('z', 90)
rod:scale(1.4, 1, 1)
rod:set_material(blue)
local u = gr.union('union', ball, rod)
u:translate(-3.2, 0, -1)
root:add_child(u)

-- Difference: a cube with a sphere carved out of it.
local block = gr.cube('block')
block:translate(-0.5, -0.5, -0.5)
block:scale(1.6, 1.6, 1.6)
block:set_material(blue)
local scoop = gr.sphere('scoop')
scoop:set_material(gold)
local d = gr.difference('difference', block, scoop)
d:rotate('y', 30)
d:translate(0, -0.2, -1)
root:add_child(d)

-- Intersection: a sphere and a cube (a rounded die).
local s2 = gr.sphere('s2')
s2:set_material(green)
local c2 = gr.cube('c2')
c2:translate(-0.5, -0.5, -0.5)
c2:scale(1.5, 1.5, 1.5)
c2:set_material(gold)
local i = gr.intersection('intersection', s2, c2)
i:rotate('y', -25)
i:translate(3.2, -0.2, -1)
root:add_child(i)

-- Nested, with a mesh operand: an icosahedron drilled along x, then along z.
local gem = gr.mesh('gem', 'meshes/ico.obj')
gem:set_material(plum)
local drill = gr.cylinder('drill')
drill:scale(0.35, 2, 0.35)
drill:rotate('z', 90)
drill:set_material(gold)
local drill2 = gr.cylinder('drill2')
drill2:scale(0.35, 2, 0.35)
drill2:rotate('x', 90)
drill2:set_material(gold)
local nested = gr.difference('drilled twice', gr.difference(gem, drill), drill2)
nested:scale(0.9, 0.9, 0.9)
nested:rotate('y', 25)
nested:translate(-1.4, -0.1, 1.9)
root:add_child(nested)
-- The same CSG node instanced a second time, turned: CSG solids are nodes like any other.
local again = gr.node('again')
again:add_child(nested)
again:translate(2.8, 0, 0)
again:rotate('y', 20)
root:add_child(again)

local key = gr.light({-6, 10, 10}, {0.85, 0.85, 0.85}, {1, 0, 0})
local fill = gr.light({8, 6, 6}, {0.3, 0.3, 0.35}, {1, 0, 0})
gr.render(root, 'csg.png', 512, 384, {0, 3.5, 9}, {0, -3.5, -9}, {0, 1, 0}, 45,
          {0.25, 0.25, 0.25}, {key, fill})
