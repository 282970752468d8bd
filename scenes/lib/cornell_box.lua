-- lib/cornell_box.lua: Mitsuba 3's built-in Cornell box (mi.cornell_box()) in gr, shared by
-- the scenes that use it (`local cornell = require 'lib.cornell_box'`). Geometry,
-- reflectances, emitter radiance and camera are those of
-- ../shared/reference-scenes/cornell_box.json (Mitsuba 3.9.1); docs/cornell.md compares
-- rt's render with Mitsuba's and tests/test_cornell.py checks every world corner.
--
-- Mitsuba's canonical rectangle is x, y in [-1, 1] at z = 0 with normal +z, its cube
-- [-1, 1]^3. gr.rectangle is x, z in [-1, 1] at y = 0 with normal +y and gr.cube the unit
-- cube [0, 1]^3, so each node below is placed directly from its world corners: the walls
-- by turning the +y normal to face into the box, the boxes by centring the unit cube,
-- doubling it to [-1, 1]^3 and then applying Mitsuba's scale, rotation and translation.
-- The room is [-1, 1]^3; the camera looks down -z from z = 3.9 (red wall on the left).
--
-- cornell.room{light = false} leaves the ceiling light out (a scene then brings its own).
-- It returns the room node and its materials.

local M = {}

M.white = gr.material{kd = {0.885809, 0.698859, 0.666422}}
M.green = gr.material{kd = {0.105421, 0.37798, 0.076425}}
M.red   = gr.material{kd = {0.570068, 0.0430135, 0.0443706}}
-- The light has the white BSDF too, and emits on its front (lower, -y) side.
M.light = gr.material{kd = {0.885809, 0.698859, 0.666422}, emission = {18.387, 13.9873, 6.75357}}

-- The camera of mi.cornell_box(), as gr.render's eye, view, up and fovy.
M.eye, M.view, M.up, M.fovy = {0, 0, 3.9}, {0, 0, -1}, {0, 1, 0}, 39.3077
-- The render options of the comparisons with Mitsuba (docs/cornell.md).
function M.options(extra)
  local o = {integrator = 'path', max_depth = 8, spp = 64, background = {0, 0, 0},
             filter = 'gaussian', tonemap = 'srgb'}
  for k, v in pairs(extra or {}) do o[k] = v end
  return o
end

function M.room(opts)
  opts = opts or {}
  local white, green, red = M.white, M.green, M.red
  local room = gr.node('cornell')

  local function wall(name, material)
    local r = gr.rectangle(name)
    r:set_material(material)
    room:add_child(r)
    return r
  end

  local floor = wall('floor', white)     -- y = -1, facing up (+y): gr.rectangle as it is
  floor:translate(0, -1, 0)

  local ceiling = wall('ceiling', white) -- y = +1, facing down
  ceiling:rotate('x', 180)
  ceiling:translate(0, 1, 0)

  local back = wall('back', white)       -- z = -1, facing the camera (+z)
  back:rotate('x', 90)
  back:translate(0, 0, -1)

  local green_wall = wall('green-wall', green)  -- x = +1 (image right), facing -x
  green_wall:rotate('z', 90)
  green_wall:translate(1, 0, 0)

  local red_wall = wall('red-wall', red)        -- x = -1 (image left), facing +x
  red_wall:rotate('z', -90)
  red_wall:translate(-1, 0, 0)

  -- The light: 0.46 x 0.38 just under the ceiling (y = 0.99), x in [-0.23, 0.23],
  -- z in [-0.18, 0.2], shining down.
  if opts.light ~= false then
    local light = wall('light', M.light)
    light:rotate('x', 180)
    light:scale(0.23, 1, 0.19)
    light:translate(0, 0.99, 0.01)
  end

  local function box(name, sx, sy, sz, degrees_y, tx, ty, tz)
    local b = gr.cube(name)
    b:set_material(white)
    b:translate(-0.5, -0.5, -0.5)        -- the unit cube centred on the origin ...
    b:scale(2 * sx, 2 * sy, 2 * sz)      -- ... as Mitsuba's [-1, 1]^3, scaled by Mitsuba's factors
    b:rotate('y', degrees_y)
    b:translate(tx, ty, tz)
    room:add_child(b)
  end
  box('small-box', 0.3, 0.3, 0.3, -17, 0.335, -0.7, 0.38)       -- 0.6 cube, right front
  box('large-box', 0.3, 0.61, 0.3, 18.25, -0.33, -0.4, -0.28)   -- 0.6 x 1.22 x 0.6, left back
  return room
end

return M
