"""Radiosity on the surfaces that have no map of the unit square (ext/integrators/
radiosity_surfels.cpp): CSG solids, blobs, implicit surfaces and quadrics are found along
isotropic lines (by Crofton's formula each crossing stands for the same share of the area)
and their crossings cut into clusters, and a plane is meshed under the rest of the scene.
And moving solids, meshed where they are at shutter open (radiosity.cpp).

The areas are checked against closed forms (a hollow ball of radius 1: its outside, 4 pi,
the sealed cavity's wall dropped; a bowl, the lower half of a ball of radius 1 less one of
radius 0.5, open above: 2 pi + pi / 2 + its rim's 3 pi / 4; a ball's lower half, a ball
and a half-space, 3 pi; an implicit torus of radii 0.7 and 0.25: 4 pi^2 R r), and
the images against the path tracer's on the Cornell box (scenes/lib/cornell_box.lua), as in
tests/test_radiosity_shapes.py.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from test_radiosity_shapes import BALL, LAMP, ROUNDED, cornell, mean, render, solution

from raytracer import _core
from raytracer.api import load
from raytracer.driver import build_core_scene

SOLIDS = """
root = gr.node('root')
inner = gr.sphere('inner')
inner:scale(0.5, 0.5, 0.5)
shell = gr.difference('shell', gr.sphere('outer'), inner)
shell:set_material(gr.material{kd = {0.5, 0.5, 0.5}})
root:add_child(shell)
hollow = gr.sphere('hollow')
hollow:scale(0.5, 0.5, 0.5)
top = gr.cube('top')
top:translate(-0.5, 0, -0.5)
top:scale(3, 3, 3)
bowl = gr.difference('bowl', gr.sphere('ball'), gr.union('space', hollow, top))
bowl:set_material(gr.material{kd = {0.5, 0.5, 0.5}})
bowl:translate(-3, 0, 0)
root:add_child(bowl)
dome = gr.intersection('dome', gr.sphere('whole'), gr.plane('below'))
dome:set_material(gr.material{kd = {0.5, 0.5, 0.5}})
dome:translate(0, 0, -3)
root:add_child(dome)
local function torus(x, y, z) local q = math.sqrt(x * x + z * z) - 0.7; return q * q + y * y - 0.0625 end
t = gr.implicit('torus', torus, {bounds = {{-1.1, -0.4, -1.1}, {1.1, 0.4, 1.1}}, resolution = 48})
t:set_material(gr.material{kd = {0.5, 0.5, 0.5}})
t:translate(3, 0, 0)
root:add_child(t)
""" + LAMP


def test_solids_without_a_map_are_clustered_with_their_whole_area(write):
    sol = solution(write, SOLIDS, patch_size=0.25, max_patches=10 ** 6)
    assert sol.skipped == {} and sol.clusters > 0
    t = sol.element_table()
    area = sorted(t["area"][t["solid"] == s].sum() for s in np.unique(t["solid"]))
    torus = 4 * math.pi ** 2 * 0.7 * 0.25
    # The rectangle light (2 x 2, both sides), the torus, the half ball, the bowl and the
    # shell; the shell's cavity trades light with nothing outside it.
    assert area == pytest.approx(sorted([8.0, torus, 3 * math.pi, 3.25 * math.pi, 4 * math.pi]), rel=0.015)


def test_a_csg_solid_passes_its_light_on_and_is_gathered_where_seen(write, recwarn):
    scene = cornell(write, ROUNDED)
    sol = _core.RadiositySolution(build_core_scene(load(scene)[0]))
    assert sol.clusters > 0 and sol.skipped == {}
    rad, path = render(scene, "radiosity", 64), render(scene, "path", 512)
    # Gathered, it passed nothing on: the walls were 3% darker than the path tracer's, the
    # ball 4-5% (tests/test_radiosity_shapes.py's moving ball still is).
    assert mean(rad) == pytest.approx(mean(path), rel=0.015)
    assert mean(rad, BALL) == pytest.approx(mean(path, BALL), rel=0.05)
    assert not [w for w in recwarn if "does not mesh" in str(w.message)]


# A red slab with a round dent (a box less a ball: CSG), just inside the box's red wall.
DENTED = """
local slab = gr.cube('slab')
slab:translate(0, -0.5, -0.5)
slab:scale(0.03, 1.98, 1.98)
slab:translate(-0.99, 0, 0)
local dent = gr.sphere('dent')
dent:scale(0.4, 0.4, 0.4)
dent:translate(-0.96, 0, 0)
local panel = gr.difference('dented', slab, dent)
panel:set_material(gr.material{kd = {0.570068, 0.0430135, 0.0443706}})
root:add_child(panel)
"""


def test_a_coloured_csg_solid_tints_the_room(write):
    # Its red light reaching the floor, the boxes and the ceiling is most of the image's
    # red, as a red mesh panel's is (test_a_fine_mesh_passes_its_light_on).
    scene = cornell(write, DENTED)
    rad, path = render(scene, "radiosity", 16), render(scene, "path", 512)
    assert mean(rad) == pytest.approx(mean(path), rel=0.03)


# A blue plane just above the box's floor: meshed under the rest of the scene, it passes
# its blue light on to the walls and the boxes.
PLANE = """
local p = gr.plane('p')
p:translate(0, -0.99, 0)
p:set_material(gr.material{kd = {0.1, 0.2, 0.6}})
root:add_child(p)
"""


def test_a_plane_is_meshed_under_the_scene(write, recwarn):
    scene = cornell(write, PLANE)
    sol = _core.RadiositySolution(build_core_scene(load(scene)[0]))
    assert sol.skipped == {}
    t = sol.element_table()
    # The box spans 2 x 2 x 2 (its light a little below the ceiling): the plane's face is
    # that box's shadow on it grown by a quarter of its diagonal each way.
    planes = [s for s in np.unique(t["solid"]) if t["area"][t["solid"] == s].sum() > 10]
    assert len(planes) == 1
    rad, path = render(scene, "radiosity", 16), render(scene, "path", 512)
    assert mean(rad) == pytest.approx(mean(path), rel=0.02)
    assert not [w for w in recwarn if "does not mesh" in str(w.message)]


def test_a_plane_alone_is_left_to_gathering(write):
    lua = """
root = gr.node('root')
p = gr.plane('p')
p:set_material(gr.material{kd = {0.5, 0.5, 0.5}})
root:add_child(p)
gr.render(root, 'o.png', 8, 8, {0, 2, 8}, {0, -2, -8}, {0, 1, 0}, 50, {0, 0, 0},
          {gr.light({0, 4, 0}, {1, 1, 1}, {1, 0, 0})}, {integrator = 'radiosity'})
"""
    # Nothing else gives it an extent to be meshed in.
    assert solution(write, lua).skipped == {"plane": 1}


def test_a_moving_solid_is_meshed_where_it_is_at_shutter_open(write, recwarn):
    # The CSG ball moves 0.3 along x while the shutter is open. Its clusters are where it
    # is at open; the camera gathers it where it is at each sample's time, and the
    # solution's visibility rays between still surfaces look at times spread over the
    # shutter, so its shadow is its blur. Before, it was gathered and passed nothing on, its
    # shadow in the solution was where it stands at open, and the image was 2.7% (red) to
    # 3.4% (blue) darker than the path tracer's.
    scene = cornell(write, ROUNDED + "solid:motion{translate = {0.3, 0, 0}}\n", ", shutter = {0, 1}")
    rad, path = render(scene, "radiosity", 16), render(scene, "path", 512)
    assert mean(rad) == pytest.approx(mean(path), rel=0.012)
    assert not [w for w in recwarn if "does not mesh" in str(w.message)]
