-- cornell_lamp.lua: the Cornell box (lib/cornell_box.lua) lit only by a small lamp that faces
-- the ceiling, so that every bit of light reaches the room by way of the ceiling's bright
-- patch (issue 16, "where they win"). A path tracer finds that patch only by chance (its
-- light samples from the floor and walls see the lamp's dark underside), so it stays
-- noisy; BDPT's light subpaths start at the lamp, bounce off the ceiling, and join the
-- camera's paths from there. benchmarks/bdpt_wins.py measures the two at equal time
-- (docs/integrators.md).

local cornell = require 'lib.cornell_box'

local room = cornell.room{light = false}

-- The lamp: 0.3 x 0.3, emitting on its front (+y, up) side only, 0.1 under the ceiling
-- (an uplight); about the ceiling light's power (half its area, twice its radiance). The
-- closer it is to the ceiling, the smaller and brighter the patch that lights the room,
-- and the harder for the path tracer (benchmarks/bdpt_wins.py: 0.6 under, BDPT's RMSE at
-- equal time was 1.1x the path tracer's; 0.1 under, 0.2x).
local lamp_m = gr.material{kd = {0.885809, 0.698859, 0.666422},
                           emission = {2 * 18.387, 2 * 13.9873, 2 * 6.75357}}
local lamp = gr.rectangle('lamp')
lamp:set_material(lamp_m)
lamp:scale(0.15, 1, 0.15)
lamp:translate(0, 0.9, 0.1)
room:add_child(lamp)

gr.render(room, 'cornell_lamp.png', 512, 512,
          cornell.eye, cornell.view, cornell.up, cornell.fovy,
          {0, 0, 0}, {}, cornell.options{integrator = 'bdpt'})
