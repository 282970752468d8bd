-- Direct volume rendering (gr.volume, docs/volumes.md): a CT-like phantom, a head of nested
-- ellipsoids of different density (written by scenes/volumes/make_phantom.py), shown with
-- two transfer functions. Left: only bone shows, the skull as a translucent shell. Right: the
-- skull faint and bluish, brain tissue a pink haze, the denser lesions yellow and red, and
-- a grey ball placed in the middle of the head, composited at its depth. Both cast shadows on
-- the floor (their absorption dims the shadow rays too).
local phantom = 'volumes/phantom.nrrd'

local bone = gr.volume('bone', phantom, {transfer = {
  {0.3, 0.9, 0.85, 0.75, 0},
  {0.5, 1.0, 0.95, 0.85, 30},
  {0.7, 1.0, 0.95, 0.85, 30},
  {0.75, 1.0, 1.0, 1.0, 0},
}, step = 0.003})
local tissue = gr.volume('tissue', phantom, {transfer = {
  {0.05, 0, 0, 0, 0},
  {0.15, 0.9, 0.45, 0.45, 1.2},
  {0.25, 0.9, 0.45, 0.45, 1.2},
  {0.4, 0.4, 0.5, 0.9, 2},
  {0.65, 0.4, 0.5, 0.9, 2},
  {0.72, 1.0, 0.9, 0.2, 0},
  {0.8, 1.0, 0.9, 0.2, 60},
  {1.0, 1.0, 0.2, 0.1, 80},
}, step = 0.003})

local root = gr.node('root')
local function place(v, x)
  v:translate(-0.5, -0.5, -0.5)   -- the unit cube about its centre
  v:scale(1.8, 1.8, 1.8)
  v:rotate('y', 25)
  v:translate(x, 0.95, 0)
  root:add_child(v)
end
place(bone, -1.1)
place(tissue, 1.1)

local ball = gr.sphere('ball')
ball:scale(0.18, 0.18, 0.18)
ball:translate(1.1, 0.95, 0)
ball:set_material(gr.material({0.7, 0.7, 0.7}, {0.3, 0.3, 0.3}, 20))
root:add_child(ball)

local floor = gr.plane('floor')
floor:set_material(gr.material({0.35, 0.35, 0.4}, {0, 0, 0}, 1))
floor:translate(0, 0, 0)
root:add_child(floor)

gr.render(root, 'volume.png', 512, 288, {0, 1.6, 5.2}, {0, -0.15, -1}, {0, 1, 0}, 40, {0.25, 0.25, 0.25},
          {gr.light({3, 6, 5}, {0.9, 0.9, 0.9}, {1, 0, 0})}, {background = {0.05, 0.05, 0.08}})
