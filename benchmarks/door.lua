-- Veach's door scene, simplified (benchmarks/mlt_wins.py --scene door): a closed room seen
-- from inside, lit only through a narrow slit in its back wall. Beyond the slit a second
-- room holds the light, a panel facing away from the slit; the camera stands by the slit
-- looking away from it: everything it sees is lit by light that bounced off the far room's
-- walls, found the slit, and bounced again in the camera's room.
root = gr.node('root')
local wall = gr.material{kd = {0.7, 0.7, 0.7}}
local floor = gr.material{kd = {0.6, 0.5, 0.4}}
local lamp = gr.material{kd = {0, 0, 0}, emission = {300, 300, 300}}

local function box(name, x0, y0, z0, x1, y1, z1, mat)
  local c = gr.cube(name)
  c:scale(x1 - x0, y1 - y0, z1 - z0)
  c:translate(x0, y0, z0)
  c:set_material(mat)
  root:add_child(c)
end

-- The camera's room: x -2..2, y 0..2.5, z -3..1.
box('floor', -2.1, -0.1, -5.1, 2.1, 0, 1.1, floor)
box('ceiling', -2.1, 2.5, -5.1, 2.1, 2.6, 1.1, wall)
box('left', -2.1, 0, -5.1, -2, 2.5, 1.1, wall)
box('right', 2, 0, -5.1, 2.1, 2.5, 1.1, wall)
box('front', -2, 0, 1, 2, 2.5, 1.1, wall)
-- The back wall, with a slit 0.15 wide from floor to ceiling at x = 0.6.
box('back_a', -2, 0, -3.1, 0.6, 2.5, -3, wall)
box('back_b', 0.75, 0, -3.1, 2, 2.5, -3, wall)
-- The far room: z -5..-3.1, its own back wall.
box('far', -2, 0, -5.1, 2, 2.5, -5, wall)
-- The light: a panel near the slit's side of the far room, facing the far wall.
local l = gr.rectangle('lamp')
l:scale(0.4, 1, 0.4)
l:rotate('x', -90)
l:translate(-0.6, 1.4, -3.4)
l:set_material(lamp)
root:add_child(l)

gr.render(root, 'door.png', 160, 120, {0.3, 1.4, -2.7}, {-0.1, -0.3, 1}, {0, 1, 0}, 70, {0, 0, 0}, {},
  {integrator = 'path', spp = 64, max_depth = 10, background = {0, 0, 0}})
