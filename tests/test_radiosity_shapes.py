"""Radiosity on more than boxes and rectangles (ext/integrators/radiosity_mesh.cpp,
radiosity.cpp): cylinders and cones are meshed (their side up the axis and around it,
their caps as discs), and the surfaces the mesh does not carry (CSG solids, tori, implicit
surfaces ...) are lit where the camera sees them by final gathering, one light sample and
one gather ray a camera sample.

The meshes' areas are checked against the closed forms (a cylinder of radius r and height h:
2 pi r h + 2 pi r^2; a cone: pi r^2 + pi r sqrt(r^2 + h^2)). The images are checked against
the path tracer's on the Cornell box (scenes/lib/cornell_box.lua): the radiosity solution
of that box agrees with Mitsuba's to about 1% (docs/integrators.md), so what is left
between the two renders is what the new surfaces do.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from raytracer import _core
from raytracer.api import load
from raytracer.driver import RenderSettings, build_core_scene, render_job

LIB = Path(__file__).resolve().parents[1] / "scenes" / "lib" / "cornell_box.lua"


def solution(write, lua: str, **kw):
    return _core.RadiositySolution(build_core_scene(load(write("s.lua", lua))[0]), **kw)


SHAPES = """
root = gr.node('root')
c = gr.cylinder('c')
c:scale(0.5, 1.5, 0.5)
c:set_material(gr.material{kd = {0.5, 0.5, 0.5}})
root:add_child(c)
k = gr.cone('k')
k:scale(0.8, 0.6, 0.8)
k:translate(3, 0, 0)
k:set_material(gr.material{kd = {0.5, 0.5, 0.5}})
root:add_child(k)
l = gr.rectangle('l')
l:rotate('x', 180)
l:translate(1.5, 4, 0)
l:set_material(gr.material{kd = {0, 0, 0}, emission = {1, 1, 1}})
root:add_child(l)
gr.render(root, 'o.png', 16, 16, {0, 0, 8}, {0, 0, -1}, {0, 1, 0}, 50, {0, 0, 0}, {}, {integrator = 'radiosity'})
"""


def test_cylinders_and_cones_are_meshed_with_their_whole_area(write):
    sol = solution(write, SHAPES, patch_size=0.25, max_patches=10 ** 6)
    assert sol.skipped == {}
    t = sol.element_table()
    area = {s: t["area"][t["solid"] == s].sum() for s in np.unique(t["solid"])}
    r, h = 0.5, 3.0
    cylinder = 2 * math.pi * r * h + 2 * math.pi * r * r
    r, h = 0.8, 1.2
    cone = math.pi * r * r + math.pi * r * math.sqrt(r * r + h * h)
    # The rectangle light (2 x 2, both sides) and the two solids, in the scene's order.
    assert sorted(area.values()) == pytest.approx(sorted([8.0, cylinder, cone]), rel=0.01)


def cornell(write, extra: str, options: str = "") -> Path:
    write("lib/cornell_box.lua", LIB.read_text())
    return write("box.lua", f"""
local cornell = require 'lib.cornell_box'
root = gr.node('root')
root:add_child(cornell.room())
{extra}
gr.render(root, 'box.png', 32, 32, cornell.eye, cornell.view, cornell.up, cornell.fovy, {{0, 0, 0}}, {{}},
          cornell.options({{filter = 'box'{options}}}))
""")


def render(scene: Path, integrator: str, spp: int, crop=None) -> np.ndarray:
    img = render_job(load(scene)[0], RenderSettings(integrator=integrator, spp=spp, seed=3)).image[..., :3]
    if crop:
        (y0, y1), (x0, x1) = crop
        img = img[y0:y1, x0:x1]
    return img.mean(axis=(0, 1))


POST = """
post = gr.cylinder('post')
post:set_material(gr.material{kd = {0.6, 0.6, 0.6}})
post:scale(0.3, 0.7, 0.3)
post:translate(-0.35, -0.3, 0.3)
root:add_child(post)
"""


def test_a_cylinder_in_the_box_agrees_with_the_path_tracer(write, recwarn):
    scene = cornell(write, POST)
    # The whole image, and the post's own pixels (columns 8-14, rows 10-27 of 32).
    for crop in (None, ((10, 27), (8, 14))):
        rad = render(scene, "radiosity", 16, crop)
        path = render(scene, "path", 512, crop)
        assert rad == pytest.approx(path, rel=0.04), crop
    assert not [w for w in recwarn if "does not mesh" in str(w.message)]


# A CSG solid (a ball cut flat below) in the middle of the box: the mesh does not carry it,
# so where the camera sees it, it is gathered.
ROUNDED = """
a = gr.sphere('a')
b = gr.cube('b')
b:translate(-0.5, -0.3, -0.5)
b:scale(3, 3, 3)
solid = gr.intersection('cut-ball', a, b)
solid:set_material(gr.material{kd = {0.15, 0.25, 0.35}})
solid:scale(0.35, 0.35, 0.35)
solid:translate(0, -0.1, 0.2)
root:add_child(solid)
"""


def test_a_surface_it_does_not_mesh_is_lit_by_gathering(write):
    scene = cornell(write, ROUNDED)
    ball = ((13, 22), (12, 20))   # rows and columns of the 32 x 32 image inside the ball
    with pytest.warns(UserWarning, match=r"surfaces it does not mesh \(1 csg: lit where seen"):
        rad = render(scene, "radiosity", 64, ball)
    path = render(scene, "path", 512, ball)
    # Its direct light and the light the box sends it. What it misses is the light it would
    # have passed on to the walls and back: the walls are 3% darker than the path tracer's
    # here, the ball 4-5% (two seeds each). Before gathering it was black.
    assert rad == pytest.approx(path, rel=0.08)
