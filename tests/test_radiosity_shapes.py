"""Radiosity on more than boxes and rectangles (ext/integrators/radiosity_mesh.cpp,
radiosity_triangles.cpp, radiosity.cpp): cylinders, cones and tori are meshed (a side up
the axis and around it with its caps as discs; a torus around its tube and its axis), a
mesh finer than the patches is cut into clusters of its triangles, and the surfaces the
mesh does not carry (what passes max_patches) are lit where the camera
sees them by final gathering, 16 light samples and gather rays a pixel. CSG solids, blobs,
implicit surfaces and planes: tests/test_radiosity_solids.py.

The meshes' areas are checked against the closed forms (a cylinder of radius r and height h:
2 pi r h + 2 pi r^2; a cone: pi r^2 + pi r sqrt(r^2 + h^2); a torus: 4 pi^2 R r). The images are checked against
the path tracer's on the Cornell box (scenes/lib/cornell_box.lua): the radiosity solution
of that box agrees with Mitsuba's to about 1% (docs/integrators.md), so what is left
between the two renders is what the new surfaces do.
"""
from __future__ import annotations

import math
import warnings
from pathlib import Path

import numpy as np
import pytest

from raytracer import _core
from raytracer.api import load
from raytracer.driver import RenderSettings, build_core_scene, render_job

LIB = Path(__file__).resolve().parents[1] / "scenes" / "lib" / "cornell_box.lua"


def solution(write, lua: str, **kw):
    return _core.RadiositySolution(build_core_scene(load(write("s.lua", lua))[0]), **kw)


# A 2 x 2 rectangle light above the solids, and the render (the solids' areas are read
# from the solution: the image is not looked at).
LAMP = """
l = gr.rectangle('l')
l:rotate('x', 180)
l:translate(1.5, 4, 0)
l:set_material(gr.material{kd = {0, 0, 0}, emission = {1, 1, 1}})
root:add_child(l)
gr.render(root, 'o.png', 16, 16, {0, 0, 8}, {0, 0, -1}, {0, 1, 0}, 50, {0, 0, 0}, {}, {integrator = 'radiosity'})
"""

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
d = gr.torus('d', 0.3)
d:scale(0.5, 0.5, 0.5)
d:translate(-3, 0, 0)
d:set_material(gr.material{kd = {0.5, 0.5, 0.5}})
root:add_child(d)
""" + LAMP


def test_cylinders_cones_and_tori_are_meshed_with_their_whole_area(write):
    sol = solution(write, SHAPES, patch_size=0.25, max_patches=10 ** 6)
    assert sol.skipped == {}
    t = sol.element_table()
    area = {s: t["area"][t["solid"] == s].sum() for s in np.unique(t["solid"])}
    r, h = 0.5, 3.0
    cylinder = 2 * math.pi * r * h + 2 * math.pi * r * r
    r, h = 0.8, 1.2
    cone = math.pi * r * r + math.pi * r * math.sqrt(r * r + h * h)
    torus = 4 * math.pi ** 2 * 0.5 * (0.3 * 0.5)   # 4 pi^2 R r, R = 0.5 and r = 0.15 after the scale
    # The rectangle light (2 x 2, both sides) and the three solids.
    assert sorted(area.values()) == pytest.approx(sorted([8.0, cylinder, cone, torus]), rel=0.01)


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


def render(scene: Path, integrator: str, spp: int) -> np.ndarray:
    return render_job(load(scene)[0], RenderSettings(integrator=integrator, spp=spp, seed=3)).image[..., :3]


def mean(img: np.ndarray, crop=None) -> np.ndarray:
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
    rad, path = render(scene, "radiosity", 16), render(scene, "path", 512)
    # The whole image, and the post's own pixels (columns 8-14, rows 10-27 of 32).
    for crop in (None, ((10, 27), (8, 14))):
        assert mean(rad, crop) == pytest.approx(mean(path, crop), rel=0.04), crop
    assert not [w for w in recwarn if "does not mesh" in str(w.message)]


# A CSG solid (a ball cut flat below) in the middle of the box.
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
BALL = ((13, 22), (12, 20))   # rows and columns of the 32 x 32 image inside the ball


def test_a_surface_it_does_not_mesh_is_lit_by_gathering(write):
    # The patch budget holds the room but not the ball (the primitives in the scene's
    # order): where the camera sees it, it is gathered.
    room = _core.RadiositySolution(build_core_scene(load(cornell(write, ""))[0])).patches
    scene = cornell(write, ROUNDED, f", radiosity = {{max_patches = {2 * room}}}")
    with pytest.warns(UserWarning, match=r"surfaces it does not mesh \(1 surface beyond max_patches: lit where seen"):
        rad = mean(render(scene, "radiosity", 64), BALL)
    path = mean(render(scene, "path", 512), BALL)
    # Its direct light and the light the box sends it. What it misses is the light it would
    # have passed on to the walls and back: the walls are 3% darker than the path tracer's
    # here, the ball 4-5% (two seeds each). Before gathering it was black.
    assert rad == pytest.approx(path, rel=0.08)


# A red Bezier patch bulging out of the red wall into the box (gr.bezier_patch).
BULGE = """
local points = {}
for j = 0, 3 do
  for i = 0, 3 do
    local inner = (i == 1 or i == 2) and (j == 1 or j == 2)
    points[#points + 1] = {-0.99 + (inner and 0.3 or 0), -1 + 2 * j / 3, -1 + 2 * i / 3}
  end
end
local b = gr.bezier_patch('bulge', points)
b:set_material(gr.material{kd = {0.570068, 0.0430135, 0.0443706}})
root:add_child(b)
"""


def test_a_bezier_patch_passes_its_light_on(write):
    # Its patch tessellated into triangles in clusters (radiosity_triangles.cpp): it passes
    # its red light on to the room, as the path tracer's does. Gathered instead, it passed
    # nothing on and the image's red was 10.6% below the path tracer's.
    scene = cornell(write, BULGE)
    sol = _core.RadiositySolution(build_core_scene(load(scene)[0]))
    assert sol.clusters > 0 and sol.skipped == {}
    rad, path = render(scene, "radiosity", 16), render(scene, "path", 512)
    assert mean(rad) == pytest.approx(mean(path), rel=0.04)


def test_a_pixel_gathers_sixteen_times_whatever_its_spp(write):
    # At 1 spp (a classic scene's) a camera sample at a gathered surface takes 16 light
    # samples and gather rays (raytracer/radiosity.py gathers), not one: inside the CSG
    # ball the error against 64 spp was 2.2-3.6 times the mean with one (two seeds), 0.35-0.42 now.
    scene = cornell(write, ROUNDED)
    inside = (slice(15, 20), slice(14, 18))
    ref = render_job(load(scene)[0], RenderSettings(integrator="radiosity", spp=64, seed=3)).image[inside][..., :3]
    for seed in (1, 2):
        img = render_job(load(scene)[0], RenderSettings(integrator="radiosity", spp=1, seed=seed)).image[inside][..., :3]
        assert np.sqrt(((img - ref) ** 2).mean()) < 0.8 * ref.mean()


def grid_obj(n: int) -> str:
    """An n x n grid of squares on x, z in [-1, 1] at y = 0, two triangles each, facing +y."""
    v = [f"v {-1 + 2 * i / n} 0 {-1 + 2 * j / n}" for j in range(n + 1) for i in range(n + 1)]
    f = []
    for j in range(n):
        for i in range(n):
            a = j * (n + 1) + i + 1
            f += [f"f {a} {a + n + 1} {a + 1}", f"f {a + 1} {a + n + 1} {a + n + 2}"]
    return "\n".join(v + f) + "\n"


SHEETS = """
root = gr.node('root')
for k, name in ipairs({'large', 'small'}) do
  local m = gr.mesh(name, name .. '.obj')
  m:translate(3 * k, 0, 0)
  m:set_material(gr.material{kd = {0.5, 0.5, 0.5}})
  root:add_child(m)
end
l = gr.rectangle('l')
l:rotate('x', 180)
l:translate(4.5, 2, 0)
l:set_material(gr.material{kd = {0, 0, 0}, emission = {1, 1, 1}})
root:add_child(l)
gr.render(root, 'o.png', 24, 24, {4.5, 3, 6}, {0, -3, -6}, {0, 1, 0}, 50, {0, 0, 0}, {}, OPTIONS)
"""


def test_a_mesh_finer_than_the_patches_is_cut_into_clusters_and_looks_the_same(write):
    write("large.obj", grid_obj(6))    # 72 triangles on 2 x 2
    write("small.obj", grid_obj(1))    # 2
    sheet = {}
    for patch, finer in ((0.2, False), (None, True)):   # the default patch size is the scene's diagonal / 12
        options = "{integrator = 'radiosity', background = {0, 0, 0}" + (f", radiosity = {{patch_size = {patch}}}}}"
                                                                          if patch else "}")
        scene = write("s.lua", SHEETS.replace("OPTIONS", options))
        with warnings.catch_warnings(record=True) as got:
            warnings.simplefilter("always")
            job = load(scene)[0]
            sol = _core.RadiositySolution(build_core_scene(job), **({"patch_size": patch} if patch else {}))
            img = render_job(job, RenderSettings(spp=64)).image
        assert not [w for w in got if "does not mesh" in str(w.message)]
        assert sol.skipped == {}
        # Finer: the large sheet's 72 triangles make clusters of about a patch's area, a
        # face each side (the sheet's triangles are alike, so are its halves); coarser: none.
        if finer:
            assert 0 < sol.clusters <= 2 * 2 * math.ceil(4 / sol.patch_size ** 2)
        else:
            assert sol.clusters == 0
        t = sol.element_table()
        assert t["area"].sum() == pytest.approx(2 * 3 * 4.0, rel=1e-9)   # both sides of the two 2 x 2 sheets and the light
        sheet[finer] = img[:, :12, :3].mean()   # the large sheet
    assert sheet[True] == pytest.approx(sheet[False], rel=0.1)


def panel(n: int) -> str:
    """Lua: a red n x n grid of squares (two triangles each) just inside the box's red wall, facing +x."""
    return f"""
local verts, faces, n = {{}}, {{}}, {n}
for j = 0, n do for i = 0, n do verts[#verts + 1] = {{-0.99, -1 + 2 * j / n, -1 + 2 * i / n}} end end
for j = 0, n - 1 do for i = 0, n - 1 do
  local a = j * (n + 1) + i
  faces[#faces + 1] = {{a, a + n + 1, a + 1}}
  faces[#faces + 1] = {{a + 1, a + n + 1, a + n + 2}}
end end
local p = gr.mesh('panel', verts, faces)
p:set_material(gr.material{{kd = {{0.570068, 0.0430135, 0.0443706}}}})
root:add_child(p)
"""


def test_a_fine_mesh_passes_its_light_on(write):
    # 1152 triangles on the 2 x 2 wall: far finer than the patches, so clusters. Their red
    # light reaching the floor, the boxes and the ceiling is most of the image's red: when
    # the panel was gathered instead (it passed nothing on) the image's red was 12% below
    # the path tracer's.
    scene = cornell(write, panel(24))
    sol = _core.RadiositySolution(build_core_scene(load(scene)[0]))
    assert sol.clusters > 0 and sol.skipped == {}
    rad, path = render(scene, "radiosity", 16), render(scene, "path", 512)
    assert mean(rad) == pytest.approx(mean(path), rel=0.04)


def test_the_patches_stay_within_half_of_max_patches(write):
    write("large.obj", grid_obj(6))
    write("small.obj", grid_obj(1))
    lua = SHEETS.replace("OPTIONS", "{integrator = 'radiosity'}")
    roomy = solution(write, lua, patch_size=0.2, max_patches=10 ** 5)
    assert roomy.skipped == {}
    tight = solution(write, lua, patch_size=0.2, max_patches=roomy.patches)
    # The light's and the small sheet's patches come first (small meshes first, whatever
    # the scene's order); the large sheet's would pass max_patches / 2.
    assert tight.skipped == {"surface beyond max_patches": 1}
    assert tight.patches <= roomy.patches // 2
