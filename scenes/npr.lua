-- Non-photorealistic rendering (course notes 30): cel shading in four bands with outlines
-- found from the ray-traced image. The silhouettes and the boundaries between objects come
-- from object changes, the box's and the cylinder's edges are creases (normals turning by
-- more than 40 degrees), and where the torus's near tube passes in front of its far one the
-- line comes from the depth jump. docs/gr-api.md, "Non-photorealistic rendering".
local root = gr.node('root')

local paper = gr.material({0.95, 0.92, 0.8}, {0, 0, 0}, 1)
local red = gr.material({0.9, 0.25, 0.2}, {0.6, 0.6, 0.6}, 40)
local blue = gr.material({0.25, 0.45, 0.9}, {0.3, 0.3, 0.3}, 20)
local green = gr.material({0.35, 0.75, 0.35}, {0, 0, 0}, 1)
local gold = gr.material({0.95, 0.75, 0.25}, {0.5, 0.5, 0.5}, 25)

local floor = gr.rectangle('floor')
floor:scale(8, 1, 6)
floor:set_material(paper)
root:add_child(floor)

local ball = gr.nh_sphere('ball', {-1.6, 1, 0}, 1)
ball:set_material(red)
root:add_child(ball)

local box = gr.cube('box')
box:translate(-0.5, 0, -0.5)
box:scale(1.4, 1.4, 1.4)
box:rotate('y', 30)
box:translate(1.2, 0, -0.6)
box:set_material(blue)
root:add_child(box)

local can = gr.cylinder('can')
can:scale(0.5, 0.8, 0.5)
can:translate(0.1, 0.8, 1.4)
can:set_material(green)
root:add_child(can)

local ring = gr.torus('ring', 0.35)
ring:scale(0.7, 0.7, 0.7)
ring:rotate('x', 20)
ring:translate(2.6, 0.5, 1.4)
ring:set_material(gold)
root:add_child(ring)

local sun = gr.light({-6, 9, 6}, {0.9, 0.9, 0.9}, {1, 0, 0})
gr.render(root, 'npr.png', 320, 200, {0, 3.2, 8}, {0, -0.35, -1}, {0, 1, 0}, 40, {0.3, 0.3, 0.3}, {sun},
          {background = {top = {0.85, 0.9, 1}, bottom = {1, 1, 1}},
           npr = {shading = 'toon', bands = 4, outline = {width = 1.5, colour = {0.05, 0.05, 0.1}, crease = 40}}})
