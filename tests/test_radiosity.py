"""Radiosity (integrator='radiosity', ext/integrators/radiosity_*.{h,cpp}): the solution
through _core.RadiositySolution (its element table) against closed forms, and the camera
pass through render_job.

Form factors. With `tolerance = 1` the solver stops after the direct step (the unshot power
is below the power emitted at once), so a receiver's irradiance is the emitter's alone: an
emitter of radiance L sends E(x) = pi L F(dx -> emitter) to a point x, and the area mean of
E over the receiver is pi L F(receiver -> emitter), the area-to-area form factor. The closed
forms (Howell's catalogue, C-11 and C-14):
  - parallel, directly opposed rectangles a x b at distance c, X = a / c, Y = b / c:
        F = 2 / (pi X Y) [ ln sqrt((1 + X^2)(1 + Y^2) / (1 + X^2 + Y^2))
                           + X sqrt(1 + Y^2) atan(X / sqrt(1 + Y^2))
                           + Y sqrt(1 + X^2) atan(Y / sqrt(1 + X^2)) - X atan X - Y atan Y ]
  - perpendicular rectangles sharing an edge of length l, the receiver w wide, the emitter
    h high, W = w / l, H = h / l:
        F = 1 / (pi W) [ W atan(1/W) + H atan(1/H) - sqrt(H^2 + W^2) atan(1 / sqrt(H^2 + W^2))
                         + 1/4 ln( (1 + W^2)(1 + H^2) / (1 + W^2 + H^2)
                                   * (W^2 (1 + W^2 + H^2) / ((1 + W^2)(W^2 + H^2)))^(W^2)
                                   * (H^2 (1 + W^2 + H^2) / ((1 + H^2)(W^2 + H^2)))^(H^2) ) ]

Energy. A closed box whose six inward faces all emit L and reflect rho (a furnace): every
point sees radiance L + L_r in every direction, L_r = rho (L + L_r), so the irradiance is
E = pi L / (1 - rho) everywhere; the shooting stops when the unshot power is below
`tolerance` of the emitted, which leaves E short by at most that share over (1 - rho).
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from raytracer import _core
from raytracer.api import load
from raytracer.driver import RenderSettings, build_core_scene, render_job

CORNELL = Path(__file__).resolve().parents[1] / "scenes" / "cornell.lua"


def solution(write, lua: str, **kw):
    job = load(write("s.lua", lua))[0]
    return _core.RadiositySolution(build_core_scene(job), **kw)


def render_line(options: str = "{integrator = 'radiosity'}") -> str:
    return ("gr.render(root, 'o.png', 16, 16, {0, 0.5, 4}, {0, 0, -1}, {0, 1, 0}, 50, {0, 0, 0}, {}, "
            f"{options})\n")


def parallel_ff(a, b, c):
    X, Y = a / c, b / c
    return 2 / (math.pi * X * Y) * (
        math.log(math.sqrt((1 + X * X) * (1 + Y * Y) / (1 + X * X + Y * Y)))
        + X * math.sqrt(1 + Y * Y) * math.atan(X / math.sqrt(1 + Y * Y))
        + Y * math.sqrt(1 + X * X) * math.atan(Y / math.sqrt(1 + X * X))
        - X * math.atan(X) - Y * math.atan(Y))


def perpendicular_ff(w, h, l):
    W, H = w / l, h / l
    s = W * W + H * H
    log = math.log((1 + W * W) * (1 + H * H) / (1 + s)
                   * (W * W * (1 + s) / ((1 + W * W) * s)) ** (W * W)
                   * (H * H * (1 + s) / ((1 + H * H) * s)) ** (H * H))
    return (W * math.atan(1 / W) + H * math.atan(1 / H) - math.sqrt(s) * math.atan(1 / math.sqrt(s))
            + log / 4) / (math.pi * W)


def test_closed_forms_are_the_catalogue_values():
    # Howell's tables: two unit squares a unit apart 0.19982; unit squares at right angles 0.20004.
    assert parallel_ff(1, 1, 1) == pytest.approx(0.19982, abs=1e-4)
    assert perpendicular_ff(1, 1, 1) == pytest.approx(0.20004, abs=1e-4)


def receiver_ff(sol, emitted: float) -> float:
    """The area mean of the receiver's (its front's, at y = 0) irradiance over pi L: its form factor."""
    t = sol.element_table()
    on = (np.abs(t["centre"][:, 1]) < 1e-9) & ~t["back"]
    E = t["irradiance"][on, 0]
    return float((t["area"][on] * E).sum() / t["area"][on].sum() / (math.pi * emitted))


# The receiver: gr.rectangle (x, z in [-1, 1], normal +y) scaled to a x b, at y = 0.
# The emitter (L = 1 in red) faces down from height c (parallel) or stands on the
# receiver's edge x = a / 2 facing -x (perpendicular).
RECEIVER = """
root = gr.node('root')
r = gr.rectangle('r')
r:scale({a} / 2, 1, {b} / 2)
r:set_material(gr.material{{kd = {{0.5, 0.5, 0.5}}}})
root:add_child(r)
e = gr.rectangle('e')
e:set_material(gr.material{{kd = {{0, 0, 0}}, emission = {{1, 1, 1}}}})
root:add_child(e)
"""


@pytest.mark.parametrize("a, b, c", [(1, 1, 1), (2, 1, 0.5), (1, 3, 2)])
def test_parallel_rectangles_form_factor(write, a, b, c):
    lua = RECEIVER.format(a=a, b=b) + f"e:scale({a} / 2, 1, {b} / 2)\ne:rotate('x', 180)\ne:translate(0, {c}, 0)\n"
    sol = solution(write, lua + render_line(), tolerance=1.0, patch_size=0.1)
    assert receiver_ff(sol, 1.0) == pytest.approx(parallel_ff(a, b, c), rel=0.01)


@pytest.mark.parametrize("w, h, l", [(1, 1, 1), (2, 1, 1), (1, 2, 3)])
def test_perpendicular_rectangles_form_factor(write, w, h, l):
    # The receiver w (along x) by l (along z); the emitter h high over its edge x = w / 2.
    lua = RECEIVER.format(a=w, b=l) + (f"e:scale({h} / 2, 1, {l} / 2)\ne:rotate('z', 90)\n"
                                       f"e:translate({w} / 2, {h} / 2, 0)\n")
    sol = solution(write, lua + render_line(), tolerance=1.0, patch_size=0.1)
    assert receiver_ff(sol, 1.0) == pytest.approx(perpendicular_ff(w, h, l), rel=0.02)


FURNACE = """
root = gr.node('root')
local m = gr.material{{kd = {{{rho}, {rho}, {rho}}}, emission = {{1, 1, 1}}}}
-- gr.rectangle faces +y: each wall turned so its front faces into the box [-1, 1]^3.
for i, t in ipairs({{ {{'x', 0, 0, -1, 0}}, {{'x', 180, 0, 1, 0}}, {{'x', 90, 0, 0, -1}},
                     {{'x', -90, 0, 0, 1}}, {{'z', -90, -1, 0, 0}}, {{'z', 90, 1, 0, 0}} }}) do
  local w = gr.rectangle('w' .. i)
  w:set_material(m)
  w:rotate(t[1], t[2])
  w:translate(t[3], t[4], t[5])
  root:add_child(w)
end
"""


@pytest.mark.parametrize("rho", [0.3, 0.6])
def test_furnace_conserves_energy(write, rho):
    sol = solution(write, FURNACE.format(rho=rho) + render_line(), tolerance=1e-4)
    assert sol.converged and sol.unshot < 1e-4
    t = sol.element_table()
    inside = ~t["back"]
    mean = float((t["area"][inside] * t["irradiance"][inside, 0]).sum() / t["area"][inside].sum())
    assert mean == pytest.approx(math.pi / (1 - rho), rel=0.02)
    # Nothing reaches the walls' outsides.
    assert np.all(t["irradiance"][~inside] == 0)


SHADOW = """
root = gr.node('root')
floor = gr.rectangle('floor')
floor:scale(2, 1, 2)
floor:set_material(gr.material{kd = {0.7, 0.7, 0.7}})
root:add_child(floor)
block = gr.cube('block')
block:translate(-0.5, 0, -0.5)
block:scale(0.6, 0.6, 0.6)
block:set_material(gr.material{kd = {0.7, 0.7, 0.7}})
root:add_child(block)
light = gr.rectangle('light')
light:scale(0.2, 1, 0.2)
light:rotate('x', 180)
light:translate(0, 2, 0)
light:set_material(gr.material{kd = {0, 0, 0}, emission = {10, 10, 10}})
root:add_child(light)
"""


def test_patches_grow_where_the_light_changes_and_as_the_tolerance_asks(write):
    loose = solution(write, SHADOW + render_line(), tolerance=0.01, patch_size=0.5, max_patches=10 ** 6)
    tight = solution(write, SHADOW + render_line(), tolerance=0.0001, patch_size=0.5, max_patches=10 ** 6)
    # The floor (4 x 4) in 8 x 8 patches a side, each block face (0.6) in 2 x 2, the light (0.4) in one a side.
    assert loose.patches == tight.patches == 2 * 64 + 6 * 4 + 2
    assert tight.elements > loose.elements > loose.patches
    # On the floor, elements are smallest around the block's shadow (|x|, |z| near 0.3).
    t = tight.element_table()
    on = (t["centre"][:, 1] == 0) & ~t["back"]
    floor = on & (t["solid"] == t["solid"][on][np.argmax(np.abs(t["centre"][on][:, 0]))])   # the widest
    r = np.max(np.abs(t["centre"][floor][:, [0, 2]]), axis=1)
    area = t["area"][floor]
    edge = np.abs(r - 0.3) < 0.15
    assert area[edge].mean() < 0.25 * area[r > 1.0].mean()


def test_one_warning_line_for_what_it_cannot_carry(write):
    lua = SHADOW + """
ball = gr.sphere('ball')
ball:translate(1, 0.5, 1)
ball:scale(0.3, 0.3, 0.3)
ball:set_material(gr.material{kd = {0.5, 0.5, 0.5}, ks = {0.5, 0.5, 0.5}, shininess = 20})
root:add_child(ball)
t = gr.sphere('t')
t:translate(-1, 0.3, 1)
t:scale(0.3, 0.3, 0.3)
root:add_child(t)
""" + render_line("{integrator = 'radiosity', radiosity = {max_patches = 2}}")
    job = load(write("s.lua", lua))[0]
    with pytest.warns(UserWarning) as got:
        render_job(job, RenderSettings(width=8, height=8))
    lines = [str(w.message) for w in got]
    assert len(lines) == 1 and "\n" not in lines[0]
    assert "Phong highlights" in lines[0] and "beyond max_patches" in lines[0]


def test_no_warning_for_a_purely_diffuse_scene(write, recwarn):
    job = load(write("s.lua", SHADOW + render_line("{integrator = 'radiosity', background = {0, 0, 0}}")))[0]
    render_job(job, RenderSettings(width=8, height=8))
    assert not [w for w in recwarn if "radiosity" in str(w.message)]


def cornell_settings(**kw):
    return RenderSettings(width=64, height=64, spp=2, **kw)


def test_saved_solution_gives_the_same_image_and_skips_the_solve(tmp_path):
    file = str(tmp_path / "cornell.rad")
    first = render_job(load(CORNELL)[0], cornell_settings(integrator="radiosity", radiosity_file=file))
    assert not first.prepass["loaded"]
    again = render_job(load(CORNELL)[0], cornell_settings(integrator="radiosity", radiosity_file=file))
    assert again.prepass["loaded"] and again.prepass["elements"] == first.prepass["elements"]
    assert np.array_equal(first.image, again.image)
    # Other settings are another solution: solved afresh (and the file rewritten).
    other = render_job(load(CORNELL)[0], cornell_settings(integrator="radiosity", radiosity_file=file,
                                                          radiosity={"tolerance": 0.01}))
    assert not other.prepass["loaded"]


def test_same_image_at_any_thread_count():
    one = render_job(load(CORNELL)[0], cornell_settings(integrator="radiosity", threads=1))
    two = render_job(load(CORNELL)[0], cornell_settings(integrator="radiosity", threads=2))
    assert np.array_equal(one.image, two.image)
    assert one.prepass["shots"] == two.prepass["shots"] and one.prepass["rays"] == two.prepass["rays"]


# A box on a wide floor under a point light, the patches few for the floor's size: the
# elements are far coarser than the pixels where the box's shadow falls.
POINT_LIT = """
root = gr.node('root')
floor = gr.rectangle('floor')
floor:scale(10, 1, 10)
floor:set_material(gr.material{kd = {0.7, 0.7, 0.7}})
root:add_child(floor)
b = gr.cube('b')
b:translate(-0.5, 0, -0.5)
b:rotate('y', 30)
b:scale(1, 1.2, 1)
b:translate(0, 0.6, 0)
b:set_material(gr.material{kd = {0.6, 0.3, 0.2}})
root:add_child(b)
gr.render(root, 'o.png', 64, 64, {0, 4, 6}, {0, -4, -6}, {0, 1, 0}, 40, {0, 0, 0},
          {gr.light({2, 4, 1}, {1, 1, 1}, {1, 0, 0.02})},
          {integrator = 'radiosity', background = {0, 0, 0}, filter = 'box', radiosity = {max_patches = 1000}})
"""


def test_point_lights_are_traced_again_by_the_camera(write, tmp_path):
    # The camera traces a point light's direct light itself (a shadow ray a light) and takes
    # the rest from the solution, so the box's shadow is as sharp as the path tracer's.
    # When the camera took all of it from the solution, the shadow had the elements' steps:
    # the worst 1% of pixels differed from the path tracer's by 30% of the image mean,
    # against 11% now (the path tracer's own noise in it), and the mean difference was 1.4%.
    job = load(write("s.lua", POINT_LIT))[0]
    file = str(tmp_path / "s.rad")
    rad = render_job(job, RenderSettings(integrator="radiosity", spp=4, seed=1, radiosity_file=file)).image[..., :3]
    path = render_job(job, RenderSettings(integrator="path", spp=256, seed=2)).image[..., :3]
    diff = np.abs(rad - path).mean(axis=2)
    assert rad.mean() == pytest.approx(path.mean(), rel=0.01)
    assert np.percentile(diff, 99) < 0.18 * path.mean()
    assert diff.mean() < 0.01 * path.mean()
    # The solution's point-light part is in the file: a view read back is the same image.
    again = render_job(job, RenderSettings(integrator="radiosity", spp=4, seed=1, radiosity_file=file))
    assert again.prepass["loaded"] and np.array_equal(again.image[..., :3], rad)


def test_a_solution_file_of_another_version_is_solved_again(write, tmp_path):
    job = load(write("s.lua", POINT_LIT))[0]
    file = tmp_path / "s.rad"
    render_job(job, RenderSettings(width=16, height=16, integrator="radiosity", radiosity_file=str(file)))
    data = bytearray(file.read_bytes())
    current = bytes(data[:8])   # RTRAD and the format's version
    assert current.startswith(b"RTRAD") and current != b"RTRAD001"
    data[5:8] = b"001"   # the first format, before the point lights' part was kept
    file.write_bytes(bytes(data))
    again = render_job(job, RenderSettings(width=16, height=16, integrator="radiosity", radiosity_file=str(file)))
    assert not again.prepass["loaded"]
    assert file.read_bytes()[:8] == current
