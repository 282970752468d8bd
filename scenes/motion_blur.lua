-- Motion blur (docs/sampling.md, "Motion blur"): a ball thrown to the right and rising,
-- a cube spinning about its vertical axis, and a static pillar that stays sharp.
-- The shutter is open for the whole frame; n:motion says what each node does while it is.
red = gr.material({0.85, 0.15, 0.1}, {0.6, 0.6, 0.6}, 40)
blue = gr.material({0.15, 0.3, 0.85}, {0.4, 0.4, 0.4}, 25)
grey = gr.material({0.75, 0.75, 0.7}, {0.0, 0.0, 0.0}, 1)
gold = gr.material({0.8, 0.6, 0.2}, {0.5, 0.5, 0.5}, 30)

scene = gr.node('scene')

floor = gr.cube('floor')
floor:set_material(grey)
floor:scale(14, 0.2, 8)
floor:translate(-7, -1.2, -6)
scene:add_child(floor)

-- The ball: at shutter open at x = -3, at close 2.5 further right and 0.6 higher.
ball = gr.sphere('ball')
ball:set_material(red)
ball:scale(0.7, 0.7, 0.7)
ball:translate(-3, 0, -1)
ball:motion{translate = {2.5, 0.6, 0}}
scene:add_child(ball)

-- The spinning cube is a mesh: a motion-blurred Embree instance. It turns 60 degrees
-- about its own vertical axis (the motion comes before the translate, so it spins in place).
spinner = gr.mesh('spinner', 'meshes/cube.obj')
spinner:set_material(blue)
spinner:translate(-0.5, -0.5, -0.5)   -- centre the unit cube on its origin
spin = gr.node('spin')
spin:add_child(spinner)
spin:scale(1.4, 1.4, 1.4)
spin:motion{rotate = {'y', 60}}
spin:rotate('x', 20)
spin:translate(2.4, 0.1, -1.5)
scene:add_child(spin)

-- A static pillar between them.
pillar = gr.cylinder('pillar')
pillar:set_material(gold)
pillar:scale(0.45, 1.1, 0.45)
pillar:translate(0.2, 0, -3)
scene:add_child(pillar)

gr.render(scene, 'motion_blur.png', 320, 180,
          {0, 1.2, 8}, {0, -1.2, -8}, {0, 1, 0}, 40,
          {0.3, 0.3, 0.3}, {gr.light({-4, 6, 6}, {0.9, 0.9, 0.9}, {1, 0, 0})},
          {spp = 64, shutter = {0, 1}})
