-- cornell.lua: Mitsuba 3's built-in Cornell box (mi.cornell_box()) in gr, for the path tracer.
-- The box itself is lib/cornell_box.lua (shared with the other Cornell scenes); geometry,
-- reflectances, emitter radiance and camera are those of
-- ../shared/reference-scenes/cornell_box.json (Mitsuba 3.9.1). docs/cornell.md compares
-- rt's render with Mitsuba's and tests/test_cornell.py checks every world corner.

local cornell = require 'lib.cornell_box'

local room = cornell.room()

gr.render(room, 'cornell.png', 512, 512,
          cornell.eye, cornell.view, cornell.up, cornell.fovy,
          {0, 0, 0}, {}, cornell.options())
