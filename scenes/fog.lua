-- fog.lua: light shafts under Whitted (issue 17 item 3, docs/media.md). A lamp behind a
-- slatted screen shines through thin fog (the render option medium=): the fog scatters
-- its light toward the camera where the slats let it through, so shafts fan out from the
-- screen and the slats' shadows cross them. In front, a ball of smoky glass: a glass
-- boundary holding a medium that absorbs and scatters (n:set_medium), its light gathered
-- along the refracted rays inside. Whitted ray marches the media (48 points a ray, a
-- shadow ray to the lamp from each), so the image is deterministic.

local root = gr.node('root')

local floor = gr.rectangle('floor')
floor:scale(12, 1, 12)
floor:set_material(gr.material{kd = {0.35, 0.32, 0.3}, ks = {0.1, 0.1, 0.1}, shininess = 20})
root:add_child(floor)

-- The screen: vertical slats across x at z = -2, from the floor up to 3.
local wood = gr.material{kd = {0.35, 0.22, 0.12}, ks = {0.05, 0.05, 0.05}, shininess = 10}
for i = -5, 5 do
  local slat = gr.cube('slat' .. i)
  slat:translate(-0.5, 0, -0.5)
  slat:scale(0.22, 3, 0.1)
  slat:translate(i * 0.45, 0, -2)
  slat:set_material(wood)
  root:add_child(slat)
end
local beam = gr.cube('beam')
beam:translate(-0.5, 0, -0.5)
beam:scale(5.4, 0.25, 0.12)
beam:translate(0, 3, -2)
beam:set_material(wood)
root:add_child(beam)

-- Smoky glass: a clear boundary (Fresnel-weighted reflection and refraction) around a
-- grey-blue medium.
local glass = gr.material{kd = {0, 0, 0}, ks = {0.6, 0.6, 0.6}, shininess = 200, transmit = 0.95, ior = 1.5}
local ball = gr.sphere('smoky-glass')
ball:scale(0.6, 0.6, 0.6)
ball:translate(0.9, 0.6, 0.8)
ball:set_material(glass)
ball:set_medium(gr.medium{sigma_a = {0.3, 0.25, 0.1}, sigma_s = {1.5, 1.6, 1.9}, g = 0.2})
root:add_child(ball)

local pillar = gr.cylinder('pillar')
pillar:scale(0.25, 0.7, 0.25)      -- gr.cylinder: radius 1 about y, y in [-1, 1]
pillar:translate(-1.2, 0.7, 0.6)
pillar:set_material(gr.material{kd = {0.7, 0.7, 0.75}, ks = {0.3, 0.3, 0.3}, shininess = 40})
root:add_child(pillar)

local lamp = gr.light({0, 2.2, -4.5}, {60, 54, 45}, {1, 0, 0.5})
local fill = gr.light({3, 5, 6}, {0.25, 0.25, 0.3}, {1, 0, 0})

gr.render(root, 'fog.png', 480, 300,
          {0, 1.3, 4.5}, {0, -0.1, -1}, {0, 1, 0}, 55,
          {0.04, 0.04, 0.05}, {lamp, fill},
          {integrator = 'whitted', spp = 4, background = {0, 0, 0},
           medium = gr.medium{sigma_a = 0.01, sigma_s = 0.06, g = 0.6}})
