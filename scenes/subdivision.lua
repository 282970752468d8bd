-- Subdivision surfaces (course notes 29): gr.mesh's subdivide option. Behind, the control
-- meshes as they are (flat); in front, their limit surfaces: the cut gem (an octagon and
-- quads) and the square ring of 16 quads by Catmull-Clark, the icosahedron by Loop; and on
-- the right an open wavy sheet, whose boundary is the cubic B-spline of its edge polygon
-- and whose corners stay put.
local root = gr.node('root')

local function place(node, material, x, y, z, s, turn)
  node:set_material(material)
  node:rotate('y', turn)
  node:scale(s, s, s)
  node:translate(x, y, z)
  root:add_child(node)
end

local violet = gr.material({0.45, 0.25, 0.65}, {0.5, 0.5, 0.5}, 40)
local copper = gr.material({0.8, 0.45, 0.25}, {0.6, 0.5, 0.4}, 60)
local teal = gr.material({0.15, 0.55, 0.55}, {0.5, 0.5, 0.5}, 50)
local cream = gr.material({0.85, 0.8, 0.65}, {0.3, 0.3, 0.3}, 20)

place(gr.mesh('gem cage', 'meshes/gem.obj'), violet, -3.2, 0.7, -2.5, 0.8, 0)
place(gr.mesh('ring cage', 'meshes/ring.obj'), copper, -0.6, 0.25, -2.5, 0.9, 20)
place(gr.mesh('ico cage', 'meshes/ico.obj'), teal, 1.9, 0.8, -2.5, 0.8, 0)

place(gr.mesh('pebble', 'meshes/gem.obj', {subdivide = 'catmull-clark', level = 3}), violet, -3.0, 0.7, 0.6, 1.1, 0)
place(gr.mesh('ring', 'meshes/ring.obj', {subdivide = 'catmull-clark', level = 3}), copper, -0.4, 0.32, 0.6, 1.3, 20)
place(gr.mesh('ball', 'meshes/ico.obj', {subdivide = 'loop', level = 3}), teal, 2.0, 0.95, 0.6, 1.1, 0)

local sheet = gr.mesh('sheet', 'meshes/sheet.obj', {subdivide = 'catmull-clark', level = 4})
sheet:rotate('x', 30)
place(sheet, cream, 4.4, 1.2, -0.6, 0.6, -30)

local floor = gr.cube('floor')
floor:translate(-0.5, -1, -0.5)
floor:scale(30, 1, 20)
floor:set_material(gr.material({0.55, 0.55, 0.55}, {0, 0, 0}, 1))
root:add_child(floor)

gr.render(root, 'subdivision.png', 640, 360, {0.5, 3.4, 7.8}, {0, -2.9, -8.2}, {0, 1, 0}, 42, {0.3, 0.3, 0.35},
          {gr.light({-8, 12, 10}, {0.85, 0.82, 0.78}, {1, 0, 0}), gr.light({10, 6, 6}, {0.25, 0.25, 0.3}, {1, 0, 0})})
