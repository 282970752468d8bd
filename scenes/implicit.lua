-- Implicit surfaces (course notes 29.9; docs/gr-api.md, gr.implicit and gr.implicit_points):
-- a torus given as a Lua function, a gyroid (a triply periodic minimal surface) clipped by
-- its sampling box, and the smooth surface that radial basis functions fit through 14 points
-- with their normals.
-- a torus as a function, a gyroid clipped by its box, and a surface through 14 points
local function torus(x, y, z) local q = math.sqrt(x * x + z * z) - 0.7; return q * q + y * y - 0.0625 end
local t = gr.implicit('torus', torus, {bounds = {{-1.1, -0.4, -1.1}, {1.1, 0.4, 1.1}}, resolution = 48})
t:set_material(gr.material({0.8, 0.4, 0.2}, {0.4, 0.4, 0.4}, 30))
t:translate(-1.2, 0, 0)
local g = gr.implicit('gyroid', function(x, y, z)
  return math.sin(6 * x) * math.cos(6 * y) + math.sin(6 * y) * math.cos(6 * z) + math.sin(6 * z) * math.cos(6 * x)
end, {bounds = {{-0.8, -0.8, -0.8}, {0.8, 0.8, 0.8}}})
g:set_material(gr.material({0.2, 0.5, 0.8}, {0.4, 0.4, 0.4}, 30))
g:translate(2, 0, 0)
local points, normals = {{0, 0.8, 0}, {0, -0.8, 0}}, {{0, 1, 0}, {0, -1, 0}}
for i = 0, 11 do
  local a = i * math.pi / 6
  points[#points + 1] = {math.cos(a), 0, math.sin(a)}
  normals[#normals + 1] = {math.cos(a), 0, math.sin(a)}
end
local fit = gr.implicit_points('fit', points, normals, {resolution = 40})
fit:scale(0.6, 0.6, 0.6)
fit:translate(0.3, 0, 1.5)
fit:set_material(gr.material({0.3, 0.7, 0.3}, {0.4, 0.4, 0.4}, 30))
local root = gr.node('root')
root:add_child(t)
root:add_child(g)
root:add_child(fit)
gr.render(root, 'implicit.png', 480, 300, {0, 2.2, 5}, {0, -2.2, -5}, {0, 1, 0}, 45, {0.2, 0.2, 0.2},
          {gr.light({4, 6, 6}, {0.8, 0.8, 0.8}, {1, 0, 0})})
