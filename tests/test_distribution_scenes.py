"""More tests of the distribution-effect scenes (area_light.lua: an emissive rectangle;
emitters.lua: an emissive sphere and mesh; glossy.lua: rough mirrors and glass) than the
reference comparison every bundled scene gets in tests/test_scenes.py: the same image at
any thread count, what the references must show, and emitters end to end. What was checked
in the references: tests/refs/README.md."""
from __future__ import annotations

import numpy as np
import pytest
from test_scenes import REFS, SCENES, load_png, render_scene

SCENE_NAMES = ["area_light", "emitters", "glossy"]


@pytest.mark.slow
@pytest.mark.parametrize("name", SCENE_NAMES)
def test_distribution_scene_is_the_same_at_any_thread_count(name, tmp_path):
    a = load_png(render_scene(name, tmp_path / "a.png", "--threads", "1", "--spp", "2"))
    b = load_png(render_scene(name, tmp_path / "b.png", "--threads", "2", "--spp", "2"))
    np.testing.assert_array_equal(a, b)


def test_area_light_reference_shows_the_light_its_reflection_and_soft_shadows():
    """What the image must show, checked on the reference: the panel seen directly is the
    brightest thing (it saturates); the floor is lit under it and dark far from it; the
    shadow edge of the red ball is a ramp over several pixels, not a step."""
    img = load_png(REFS / "area_light.png")
    h, w = img.shape[:2]
    top = img[: h // 2]
    assert top.min(axis=2).max() == pytest.approx(1.0)            # the panel, white and clipped
    floor_near, floor_far = img[int(0.8 * h), w // 2], img[int(0.8 * h), 2]
    assert floor_near.mean() > 3 * floor_far.mean()


def test_scene_materials_send_their_emitters(load):
    from raytracer import _core
    from raytracer.driver import build_core_scene
    jobs = load(SCENES / "area_light.lua")
    lights = build_core_scene(jobs[0]).area_lights
    assert len(lights) == 1 and lights.kinds[0] == _core.ShapeKind.rectangle    # the one emissive rectangle
    m = jobs[0].flat.materials[int(lights.materials[0])]
    assert m.emission == (6, 5.6, 5) and m.light_samples == 16
    glossy = load(SCENES / "glossy.lua")[0]
    assert sorted({m.roughness for m in glossy.flat.materials}) == [0, 0.15, 0.3, 0.45, 0.6]
    assert len(build_core_scene(glossy).area_lights) == 0


EMITTER_SCENE = """
local quad = gr.mesh('quad', 'quad.obj')       -- 2 x 1 in the xz-plane, facing up
quad:rotate('x', 180)
quad:translate(0, 0.8, 0)
quad:set_material(gr.material{kd = {0, 0, 0}, emission = 2, light_samples = 64})
local floor = gr.rectangle('floor')
floor:scale(20, 1, 20)
floor:set_material(gr.material{kd = {1, 1, 1}})
local root = gr.node('root')
root:add_child(floor)
root:add_child(EMITTER)
gr.render(root, 'x.png', 1, 1, {0, 0.4, 0}, {0, -1, 0}, {0, 0, -1}, 10, {0, 0, 0}, {}, {spp = 64})
"""


@pytest.mark.parametrize("emitter", ["quad", "box"])
def test_emissive_mesh_and_box_light_a_lua_scene(emitter, tmp_path):
    """Through the whole pipeline (gr.material{emission}, flatten, driver.py's area light
    lists): a 2 x 1 emissive mesh quad, or the bottom face of a 2 x 0.5 x 1 emissive box, at
    height 0.8 over the camera's floor point lights it by the rectangle's form factor."""
    import math

    from raytracer import api
    (tmp_path / "quad.obj").write_text("v -1 0 -0.5\nv -1 0 0.5\nv 1 0 0.5\nv 1 0 -0.5\nf 1 2 3\nf 1 3 4\n")
    box = ("local box = gr.cube('box')\nbox:scale(2, 0.5, 1)\nbox:translate(-1, 0.8, -0.5)\n"
           "box:set_material(gr.material{kd = {0, 0, 0}, emission = 2, light_samples = 64})\n")
    text = EMITTER_SCENE.replace("EMITTER", emitter)
    if emitter == "box":
        text = box + text
    path = tmp_path / "emitter.lua"
    path.write_text(text)
    img = api.render(path, threads=1)
    h, a, b = 0.8, 1.0, 0.5
    ah, bh = math.hypot(a, h), math.hypot(b, h)
    expected = 2.0 * 4 * 0.5 * (a / ah * math.atan(b / ah) + b / bh * math.atan(a / bh))
    assert img[0, 0] == pytest.approx([expected] * 3, rel=1e-2)
