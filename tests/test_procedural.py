"""The procedural modules rt ships (issue 18, item 4: `require 'rt.terrain'`, 'rt.lsystem',
'rt.particles', 'rt.buildings', and 'rt.random' under them): L-system strings against
ABOP's published expansions, the turtle's geometry hit where the turtle went, terrain and
particles deterministic per seed and true to their definitions (the terrain's height
function on its mesh, particles on their ballistic paths), split-grammar scopes, and
one-line errors for bad options."""
from __future__ import annotations

import numpy as np
import pytest

from raytracer.driver import build_core_scene
from raytracer.errors import RtError

RENDER = "gr.render(root, 'x.png', 4, 4, {0, 0, 10}, {0, 0, -1}, {0, 1, 0}, 50, {0, 0, 0}, {})\n"


def printed(write, load, capsys, body, render=True):
    """What the script printed (its stderr lines), after loading it."""
    path = write("p.lua", body + ("local root = gr.node('root')\n" + RENDER if render else ""))
    jobs = load(path)
    return capsys.readouterr().err.splitlines(), jobs


# -- rt.lsystem ---------------------------------------------------------------------------
def test_expand_matches_the_published_strings(write, load, capsys):
    # ABOP section 1.2: Lindenmayer's algae (a -> ab, b -> a), and the Koch curve's first step
    out, _ = printed(write, load, capsys, """
        local lsystem = require 'rt.lsystem'
        print(lsystem.expand('a', {a = 'ab', b = 'a'}, 5))
        print(lsystem.expand('F', {F = 'F+F-F-F+F'}, 2))
        print(#lsystem.expand('F', {F = 'F+F-F-F+F'}, 5))
    """)
    assert out[0] == "abaababaabaab"
    assert out[1] == "F+F-F-F+F+F+F-F-F+F-F+F-F-F+F-F+F-F-F+F+F+F-F-F+F"
    assert out[2] == str(5**5 + 4 * sum(5**i for i in range(5)))


def test_stochastic_and_function_rules_are_deterministic_per_seed(write, load, capsys):
    out, _ = printed(write, load, capsys, """
        local lsystem = require 'rt.lsystem'
        local rules = {F = {{1, 'F[+F]F'}, {1, 'F[-F]F'}, {2, 'FF'}}}
        print(lsystem.expand('F', rules, 4, 7))
        print(lsystem.expand('F', rules, 4, 7))
        print(lsystem.expand('F', rules, 4, 8))
        -- a parametric-style rule: a function of the generator and the symbol
        print(lsystem.expand('X', {X = function(rng, s) return rng:uniform() < 0.5 and 'aX' or 'bX' end}, 6, 3))
    """)
    assert out[0] == out[1] and out[0] != out[2]
    assert set(out[0]) <= set("F[]+-")
    assert len(out[3]) == 7 and out[3].endswith("X") and set(out[3][:-1]) <= {"a", "b"}


@pytest.mark.parametrize("call, message", [
    ("lsystem.expand('F', {F = 'FF'}, 30)", "lsystem.expand: the string grew past 10000000 symbols"),
    ("lsystem.expand('F', {FF = 'F'}, 1)", "lsystem.expand: rules: keys must be one-character symbols, got FF"),
    ("lsystem.expand('F', {F = 3}, 1)", "rules['F']: a string, a list of {weight, string} or a function expected"),
    ("lsystem.expand('F', {}, -1)", "argument 3 (iterations): a whole number >= 0 expected, got -1"),
    ("lsystem.turtle('F]')", "lsystem.turtle: a ] at symbol 2 closes no ["),
    ("lsystem.turtle('F', {angle = 'x'})", "lsystem.turtle: angle: a finite number expected, got x"),
])
def test_lsystem_errors_are_one_line_at_the_callers_line(write, load, call, message):
    path = write("bad.lua", f"local lsystem = require 'rt.lsystem'\nlocal x = {call}\n")
    with pytest.raises(RtError) as e:
        load(path)
    assert e.value.line == 2 and message in e.value.message, str(e.value)


def test_the_turtle_draws_where_it_goes(write, load):
    # F+F at 90 degrees: up the y axis from the origin to (0, 1, 0), then along -x to (-1, 1, 0)
    # ('+' turns the heading towards the turtle's left, -x at the start); f moves without drawing.
    path = write("t.lua", "local lsystem = require 'rt.lsystem'\n"
                 "local root, n = lsystem.turtle('F+FfF', {angle = 90, step = 1, radius = 0.1})\n"
                 "assert(n == 3, n)\n" + RENDER)
    scene = build_core_scene(load(path)[0])
    scene.commit()
    o = np.array([[0, 0.5, 5], [-0.5, 1, 5], [0.5, 1, 5], [0, 1.5, 5], [-1.5, 1, 5], [-2.5, 1, 5], [-3.5, 1, 5]], float)
    t, _, _ = scene.intersect(o, np.tile([0.0, 0, -1], (len(o), 1)))
    np.testing.assert_allclose(t[[0, 1, 5]], 4.9, atol=1e-4)
    assert np.isinf(t[[2, 3, 4, 6]]).all()


# -- rt.terrain ---------------------------------------------------------------------------
def test_terrain_is_deterministic_and_its_height_function_is_its_surface(write, load, capsys):
    out, jobs = printed(write, load, capsys, """
        local terrain = require 'rt.terrain'
        local a, ha = terrain.fractal{size = 8, levels = 4, height = 2, seed = 5}
        local b, hb = terrain.fractal{size = 8, levels = 4, height = 2, seed = 5}
        local c, hc = terrain.fractal{size = 8, levels = 4, height = 2, seed = 6}
        local lo, hi = math.huge, -math.huge
        for i = 0, 16 do for j = 0, 16 do
          local h = ha(-4 + j * 0.5, -4 + i * 0.5)
          lo, hi = math.min(lo, h), math.max(hi, h)
        end end
        print(ha(1.3, -0.7) == hb(1.3, -0.7), ha(1.3, -0.7) ~= hc(1.3, -0.7), lo, hi)
        for _, p in ipairs({{0.3, 0.2}, {-2.1, 3.3}, {1.7, -1.1}}) do print(p[1], p[2], ha(p[1], p[2])) end
        root = gr.node('root')
        root:add_child(a)
    """ + RENDER, render=False)
    assert out[0].split("\t")[:2] == ["true", "true"]
    assert float(out[0].split("\t")[2]) == 0 and float(out[0].split("\t")[3]) == 2
    # rays straight down onto the mesh land at height(x, z)
    path = write("t2.lua", "local terrain = require 'rt.terrain'\n"
                 "root = terrain.fractal{size = 8, levels = 4, height = 2, seed = 5}\n" + RENDER)
    scene = build_core_scene(load(path)[0])
    scene.commit()
    pts = np.array([[float(v) for v in line.split("\t")] for line in out[1:4]])
    o = np.stack([pts[:, 0], np.full(3, 10.0), pts[:, 1]], axis=1)
    t, _, _ = scene.intersect(o, np.tile([0.0, -1, 0], (3, 1)))
    np.testing.assert_allclose(10 - t, pts[:, 2], atol=1e-4)


def test_terrain_options_are_checked(write, load):
    path = write("bad.lua", "local terrain = require 'rt.terrain'\nlocal t = terrain.fractal{levels = 20}\n")
    with pytest.raises(RtError) as e:
        load(path)
    assert e.value.line == 2 and "terrain.fractal: levels: a whole number from 1 to 11 expected, got 20" in e.value.message


# -- rt.particles -------------------------------------------------------------------------
def test_particles_fly_ballistically_and_keep_their_identity_over_time(write, load, capsys):
    out, _ = printed(write, load, capsys, """
        local particles = require 'rt.particles'
        local s = particles.system{rate = 10, lifetime = 1, velocity = {0, 4, 0}, gravity = {0, -10, 0},
                                   spread = 20, seed = 3}
        local a, b = s:positions(2.0), s:positions(2.05)
        print(#a, #b)
        local byk = {}
        for _, p in ipairs(b) do byk[p[5]] = p end
        for _, p in ipairs(a) do
          local q = byk[p[5]]
          if q then print(p[5], p[1], p[2], p[3], p[4], q[1], q[2], q[3], q[4]) end
        end
        local again = particles.system{rate = 10, lifetime = 1, velocity = {0, 4, 0}, gravity = {0, -10, 0},
                                       spread = 20, seed = 3}:positions(2.0)
        print(again[1][1] == a[1][1] and again[#again][2] == a[#a][2])
    """)
    assert out[0] == "10\t10"   # born at k / 10: ten alive at any time
    assert out[-1] == "true"
    rows = np.array([[float(v) for v in line.split("\t")] for line in out[1:-1]])
    assert len(rows) >= 9
    # x, z grow linearly; y follows v t - 5 t^2; from the two times, recover each particle's
    # start velocity and check it has speed 4 within the cone (jitter 0.1 by default)
    t1, t2 = rows[:, 4], rows[:, 8]
    np.testing.assert_allclose(t2 - t1, 0.05, atol=1e-9)
    vx = (rows[:, 5] - rows[:, 1]) / 0.05
    vz = (rows[:, 7] - rows[:, 3]) / 0.05
    vy = ((rows[:, 6] + 5 * t2**2) - (rows[:, 2] + 5 * t1**2)) / 0.05
    np.testing.assert_allclose(rows[:, 2], vy * t1 - 5 * t1**2, atol=1e-9)
    speed = np.sqrt(vx**2 + vy**2 + vz**2)
    assert ((speed > 4 * 0.9 - 1e-9) & (speed < 4 * 1.1 + 1e-9)).all()
    assert (np.degrees(np.arccos(vy / speed)) <= 20 + 1e-6).all()


def test_particles_at_makes_a_node_of_spheres(write, load):
    path = write("p.lua", "local particles = require 'rt.particles'\n"
                 "local s = particles.system{rate = 50, lifetime = 1, size = 0.1}\n"
                 "root = s:at(3)\n" + RENDER)
    jobs = load(path)
    assert jobs[0].flat is not None


def test_particle_options_are_checked(write, load):
    path = write("bad.lua", "local particles = require 'rt.particles'\nlocal s = particles.system{rate = 1e9, lifetime = 1}\n")
    with pytest.raises(RtError) as e:
        load(path)
    assert e.value.line == 2 and "particles.system: rate * lifetime = 1e+09 particles alive at once" in e.value.message


# -- rt.buildings -------------------------------------------------------------------------
def test_split_grammar_scopes(write, load, capsys):
    out, _ = printed(write, load, capsys, """
        local b = require 'rt.buildings'
        local s = b.scope({0, 0, 0}, {10, 3, 1})
        local parts = b.split(s, 'x', {2, '1r', '3r', 1})
        for _, p in ipairs(parts) do print(p.origin[1], p.size[1], p.size[2]) end
        print(#b.repeat_split(s, 'x', 2.4), #b.repeat_split(s, 'x', 100))
        local house, boxes = b.building{width = 6, depth = 4, floors = 2, tile_width = 2, seed = 1}
        print(boxes)
    """)
    rows = [[float(v) for v in line.split("\t")] for line in out[:4]]
    assert rows == [[0, 2, 3], [2, 1.75, 3], [3.75, 5.25, 3], [9, 1, 3]]
    assert out[4] == "4\t1"
    # mass and roof, then per floor 3 + 3 + 2 + 2 tiles: a window and sill each, but the door
    assert int(out[5]) == 2 + 2 * (2 * 10) - 1


# -- the sandbox and the module path ------------------------------------------------------
def test_an_unknown_rt_module_names_those_there_are(write, load):
    path = write("bad.lua", "local m = require 'rt.nothing'\n")
    with pytest.raises(RtError) as e:
        load(path)
    assert e.value.line == 1 and "require: rt has no module 'rt.nothing' (it has rt.buildings, rt.lsystem, " \
        "rt.particles, rt.random, rt.terrain)" in e.value.message


def test_random_is_deterministic_and_uniform(write, load, capsys):
    out, _ = printed(write, load, capsys, """
        local random = require 'rt.random'
        local g, h = random.new(9), random.new(9)
        local same, sum, lo, hi = true, 0, 1, 0
        for i = 1, 20000 do
          local a, b = g:uniform(), h:uniform()
          same = same and a == b
          sum, lo, hi = sum + a, math.min(lo, a), math.max(hi, a)
        end
        print(same, sum / 20000, lo >= 0, hi < 1, random.at(9, 5):uniform() == random.at(9, 5):uniform())
    """)
    same, mean, lo, hi, at = out[0].split("\t")
    assert (same, lo, hi, at) == ("true", "true", "true", "true")
    assert abs(float(mean) - 0.5) < 0.01
