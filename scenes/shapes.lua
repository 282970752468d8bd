-- shapes.lua: every modelling primitive on an infinite plane. Back row: gr.cylinder,
-- gr.cone (apex up), gr.torus (tilted); front row: gr.disc and gr.rectangle (stood up
-- facing the camera), and gr.quadric (a hyperboloid of one sheet clipped to a box).
-- gr.plane is the floor: y = 0 moved down to the shapes' feet.

local floor_m = gr.material({0.55, 0.55, 0.52}, {0.05, 0.05, 0.05}, 5)
local red     = gr.material({0.80, 0.18, 0.14}, {0.6, 0.6, 0.6}, 60)
local blue    = gr.material({0.18, 0.32, 0.80}, {0.5, 0.5, 0.5}, 40)
local green   = gr.material({0.20, 0.65, 0.30}, {0.4, 0.4, 0.4}, 30)
local gold    = gr.material({0.85, 0.65, 0.15}, {0.8, 0.8, 0.6}, 90)
local plum    = gr.material({0.50, 0.22, 0.60}, {0.4, 0.4, 0.4}, 40)
local teal    = gr.material({0.10, 0.55, 0.55}, {0.3, 0.3, 0.3}, 25)

local root = gr.node('root')

local floor = gr.plane('floor')
floor:translate(0, -1, 0)
floor:set_material(floor_m)
root:add_child(floor)

local cyl = gr.cylinder('cylinder')          -- radius 1, y in [-1, 1]
cyl:scale(0.8, 1, 0.8)
cyl:translate(-3, 0, -2)
cyl:set_material(red)
root:add_child(cyl)

local cone = gr.cone('cone')                 -- apex (0, 1, 0), base radius 1 at y = -1
cone:translate(0, 0, -2)
cone:set_material(blue)
root:add_child(cone)

local torus = gr.torus('torus', 0.35)        -- major radius 1 in the xz-plane
torus:rotate('x', 60)
torus:translate(3, 0.2, -2)
torus:set_material(green)
root:add_child(torus)

local disc = gr.disc('disc')                 -- radius 1 in the xz-plane, normal +y
disc:rotate('x', 90)
disc:scale(0.8, 0.8, 0.8)
disc:translate(-3, -0.15, 1.5)
disc:set_material(gold)
root:add_child(disc)

local rect = gr.rectangle('rectangle')       -- x, z in [-1, 1] at y = 0, normal +y
rect:rotate('x', 90)
rect:rotate('y', -20)
rect:scale(0.7, 0.7, 0.7)
rect:translate(0, -0.25, 1.5)
rect:set_material(plum)
root:add_child(rect)

-- x^2 - y^2/2 + z^2 - 0.15 = 0 in the box [-1, 1]^3: a cooling-tower waist.
local hyper = gr.quadric('hyperboloid', {a = 1, b = -0.5, c = 1, j = -0.15},
                         {min = {-1, -1, -1}, max = {1, 1, 1}})
hyper:scale(0.8, 1, 0.8)
hyper:translate(3, 0, 1.5)
hyper:set_material(teal)
root:add_child(hyper)

local key = gr.light({-6, 10, 10}, {0.85, 0.85, 0.85}, {1, 0, 0})
local fill = gr.light({8, 6, 6}, {0.3, 0.3, 0.35}, {1, 0, 0})
gr.render(root, 'shapes.png', 512, 384, {0, 3.2, 9}, {0, -3.2, -9}, {0, 1, 0}, 45,
          {0.25, 0.25, 0.25}, {key, fill})
