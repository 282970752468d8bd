-- hierarchy.lua: a jointed figure in mid-stride. Every limb hangs from a gr.joint whose
-- initial angles pose it (arms swinging, elbows and knees bent, head turned and tilted),
-- so the whole pose lives in the joints' {min, init, max} ranges. A joint pivots about the
-- origin of its parent's frame, so each one sits under a "socket" node that moves that
-- origin to the shoulder, elbow, hip, ... Body parts are scaled spheres and cubes.

local skin  = gr.material({0.90, 0.72, 0.58}, {0.2, 0.2, 0.2}, 15)
local shirt = gr.material({0.20, 0.45, 0.75}, {0.3, 0.3, 0.3}, 25)
local pants = gr.material({0.25, 0.25, 0.30}, {0.2, 0.2, 0.2}, 10)
local shoe  = gr.material({0.45, 0.22, 0.10}, {0.5, 0.5, 0.5}, 60)
local hat   = gr.material({0.75, 0.12, 0.10}, {0.4, 0.4, 0.4}, 30)
local dark  = gr.material({0.05, 0.05, 0.05}, {0.8, 0.8, 0.8}, 100)
local grass = gr.material({0.35, 0.55, 0.25}, {0.0, 0.0, 0.0}, 1)

-- An ellipsoid with the given radii and centre, in the frame of whatever it is added to.
local function ellipsoid(name, radii, centre, mat)
  local s = gr.sphere(name)
  s:scale(table.unpack(radii))
  s:translate(table.unpack(centre))
  s:set_material(mat)
  return s
end

-- A joint under `parent`, pivoting at `offset` in the parent's frame.
local function socket(parent, name, offset, xrange, yrange)
  local s = gr.node(name .. '_socket')
  s:translate(table.unpack(offset))
  parent:add_child(s)
  local j = gr.joint(name, xrange, yrange)
  s:add_child(j)
  return j
end

-- An arm or a leg: upper part, a bending middle joint, lower part, and an end piece.
-- `swing` and `bend` are the initial x angles of the top and middle joints.
local function limb(parent, side, kind, at, swing, bend, upper_mat, lower_mat, end_piece)
  local prefix = kind .. '_' .. side
  local top = socket(parent, prefix .. '_top', at, {-120, swing, 120}, {-30, 0, 30})
  top:add_child(ellipsoid(prefix .. '_upper', {0.17, 0.5, 0.17}, {0, -0.45, 0}, upper_mat))
  local mid = socket(top, prefix .. '_mid', {0, -0.92, 0}, {-140, bend, 140}, {0, 0, 0})
  mid:add_child(ellipsoid(prefix .. '_lower', {0.14, 0.48, 0.14}, {0, -0.45, 0}, lower_mat))
  mid:add_child(end_piece)
  return top
end

local root = gr.node('root')

local ground = gr.nh_box('ground', {-0.5, -1, -0.5}, 1)
ground:scale(14, 0.2, 14)
ground:set_material(grass)
root:add_child(ground)

local figure = gr.node('figure')
figure:rotate('Y', 65)
figure:translate(0, 2.55, 0)
root:add_child(figure)

local chest = ellipsoid('chest', {0.55, 0.75, 0.33}, {0, 0.35, 0}, shirt)
local hips  = ellipsoid('hips', {0.48, 0.32, 0.30}, {0, -0.35, 0}, pants)
figure:add_child(chest)
figure:add_child(hips)

-- Head: turned 35 degrees to its right (towards the camera) and tipped down 10.
local neck = socket(figure, 'neck', {0, 1.05, 0}, {-40, 10, 40}, {-80, -35, 80})
neck:add_child(ellipsoid('neck_geo', {0.12, 0.18, 0.12}, {0, 0.05, 0}, skin))
neck:add_child(ellipsoid('head', {0.33, 0.38, 0.33}, {0, 0.5, 0}, skin))
local eyes = {{-0.12, 0.56, 0.28}, {0.12, 0.56, 0.28},}
for i, e in ipairs(eyes) do
  local eye = gr.nh_sphere('eye_' .. i, e, 0.055)
  eye:set_material(dark)
  neck:add_child(eye)
end
local nose = gr.nh_sphere('nose', {0, 0.47, 0.34}, 0.06)
nose:set_material(skin)
neck:add_child(nose)

local cap = gr.node('cap')
cap:rotate('Z', 12)
cap:rotate('x', -8)
cap:translate(0.02, 0.82, 0)
neck:add_child(cap)
local brim = gr.cube('brim')
brim:translate(-0.5, 0, -0.5)
brim:scale(0.8, 0.05, 0.8)
brim:translate(0, 0, 0.1)
brim:set_material(hat)
cap:add_child(brim)
local crown = gr.cube('crown')
crown:translate(-0.5, 0, -0.5)
crown:scale(0.5, 0.35, 0.5)
crown:set_material(hat)
cap:add_child(crown)

-- Arms swing opposite to the legs; elbows bend forward (negative x), knees backward.
local function hand(name) return ellipsoid(name, {0.13, 0.15, 0.13}, {0, -0.98, 0}, skin) end
local function foot(name)
  local f = gr.cube(name)
  f:translate(-0.5, -0.5, -0.3)
  f:scale(0.3, 0.16, 0.55)
  f:translate(0, -1.0, 0)
  f:set_material(shoe)
  return f
end
limb(figure, 'left',  'arm', { 0.68, 0.85, 0}, -45, -55, shirt, skin, hand('hand_left'))
limb(figure, 'right', 'arm', {-0.68, 0.85, 0},  35, -30, shirt, skin, hand('hand_right'))
limb(figure, 'left',  'leg', { 0.26, -0.55, 0},  25, 40, pants, pants, foot('foot_left'))
limb(figure, 'right', 'leg', {-0.26, -0.55, 0}, -30, 15, pants, pants, foot('foot_right'))

local sun  = gr.light({-5, 9, 8}, {0.9, 0.88, 0.8}, {1, 0, 0})
local rim  = gr.light({6, 4, -5}, {0.35, 0.35, 0.5}, {1, 0, 0})

gr.render(root, 'hierarchy.png', 320, 400,
          {1.5, 2.5, 9.5}, {-0.15, 0, -1}, {0, 1, 0}, 36,
          {0.25, 0.25, 0.25}, {sun, rim})
