"""Motion blur of a moving camera (gr.camera_path; docs/animation.md "Keyframes"): each camera
ray takes the camera where the path has it at the ray's time, so the blur follows the path;
a closed shutter, or eye/view/up tables changed after gr.camera_path gave them, is a camera
standing still; the same bits at any thread count; BDPT says once that it does not blur it."""
from __future__ import annotations

import math
import warnings

import numpy as np

from raytracer.driver import RenderSettings, render_job
from raytracer.errors import SceneWarning
from raytracer.scene.keyframes import PositionChannel, Style

# A white ball of radius 0.5 at the origin lit by ambient 1 only (a flat disc in any
# orthographic view), on black. The camera looks down -z from the path's eyes, its film 8
# units high (focal_distance 10: the path's view is a unit vector); `after` is Lua run
# between gr.camera_path and gr.render.
SCENE = """
root = gr.node('root')
s = gr.sphere('s')
s:set_material(gr.material({{1, 1, 1}}, {{0, 0, 0}}, 1))
s:scale(0.5, 0.5, 0.5)
root:add_child(s)
local eye, view, up = gr.camera_path{{ {keys}, interpolation = 'catmull-rom' }}
{after}
gr.render(root, 'x.png', 96, 64, eye, view, up, {fovy!r}, {{1, 1, 1}}, {{}},
          {{background = {{0, 0, 0}}, lens = {{type = 'ortho', focal_distance = 10}}, spp = {spp}, shutter = {{{shutter}}}}})
"""
PX = 0.125   # world units a pixel: the ortho film is 2 d tan(fovy / 2) = 8 units high at d = 10
FOVY = math.degrees(2 * math.atan(64 * PX / 2 / 10))
# The eye goes round a half circle of radius 3 about (0, 0, 10) (keys every 45 degrees,
# Catmull-Rom), from (-3, 0) at time 0 over (0, 3) at 1 to (3, 0) at 2.
ARC_TIMES = tuple(k * 0.25 for k in range(9))
ARC = tuple((-3 * math.cos(math.pi * k / 8), 3 * math.sin(math.pi * k / 8), 10.0) for k in range(9))


def scene(write, spp=64, shutter="0, 2", after="", name="cam.lua"):
    keys = ", ".join(f"{{{t!r}, eye = {{{x!r}, {y!r}, {z!r}}}, view = {{0, 0, -10}}, up = {{0, 1, 0}}}}"
                     for t, (x, y, z) in zip(ARC_TIMES, ARC))
    return write(name, SCENE.format(keys=keys, after=after, fovy=FOVY, spp=spp, shutter=shutter), dedent=False)


def centroid(img: np.ndarray) -> tuple[float, float]:
    """The image's centroid in the camera's film plane, world units from its centre."""
    h, w = img.shape
    ys, xs = np.mgrid[0:h, 0:w]
    fx, fy = PX * (xs + 0.5 - w / 2), PX * (h / 2 - ys - 0.5)
    return float((img * fx).sum() / img.sum()), float((img * fy).sum() / img.sum())


def test_the_blur_follows_the_camera_path_not_the_chord(write, load):
    """Over the 2 s shutter (frame 1, time 0) the eye sweeps the half circle; every time's
    image is the same disc, displaced by minus the eye's offset, so the blurred image's
    centroid is minus the path's mean point (y about -1.9), far from the chord (y = 0)."""
    job = load(scene(write), shutter=(0.0, 2.0))[0]
    img = render_job(job, RenderSettings(shutter=(0.0, 2.0))).image.mean(axis=2)
    cx, cy = centroid(img)
    curve = PositionChannel(ARC_TIMES, ARC, Style("catmull-rom"))
    mean = np.mean([curve.at(2 * (k + 0.5) / 4000) for k in range(4000)], axis=0)
    assert mean[1] > 1.8
    assert abs(cx + mean[0]) < 0.03 and abs(cy + mean[1]) < 0.03, (cx, cy, mean)
    # a streak along the (mirrored) arc: lit at its bottom centre, dark where the chord is
    assert img[int(32 + 3 / PX), 48] > 0.05 and img[32, 48] == 0


def test_a_closed_shutter_is_the_camera_at_the_frames_time(write, load):
    """Shutter closed: the same bits as gr.render given that place as plain tables."""
    still = load(scene(write, spp=4, shutter="0, 0"))[0]
    assert still.camera_path is None
    assert np.allclose(still.eye, ARC[0], atol=1e-12)   # frame 1: time 0, the first key
    given = ", ".join("{" + ", ".join(repr(float(x)) for x in v) + "}" for v in (still.eye, still.view, still.up))
    plain = write("plain.lua", SCENE.replace("local eye, view, up = gr.camera_path{{ {keys}, interpolation = "
                                             "'catmull-rom' }}", "local eye, view, up = {keys}").format(
        keys=given, after="", fovy=FOVY, spp=4, shutter="0, 0"), dedent=False)
    a = render_job(still, RenderSettings()).image
    b = render_job(load(plain)[0], RenderSettings()).image
    assert np.array_equal(a, b) and a.max() > 0


def test_tables_changed_after_camera_path_stand_still(write, load):
    """The script moved the eye itself: that camera, not the path's, and no blur."""
    job = load(scene(write, spp=4, after="eye = {0, 0, 10}"), shutter=(0.0, 2.0))[0]
    assert job.camera_path is None
    img = render_job(job, RenderSettings(shutter=(0.0, 2.0))).image.mean(axis=2)
    cx, cy = centroid(img)
    assert abs(cx) < 0.01 and abs(cy) < 0.01   # the ball, sharp, at the centre


def test_camera_blur_is_the_same_at_any_thread_count(write, load):
    job = load(scene(write, spp=8), shutter=(0.0, 2.0))[0]
    assert job.camera_path is not None and len(job.camera_path) == 33
    ref = render_job(job, RenderSettings(shutter=(0.0, 2.0), threads=1)).image
    assert np.array_equal(render_job(job, RenderSettings(shutter=(0.0, 2.0), threads=2)).image, ref)


def test_bdpt_says_once_that_it_does_not_blur_the_camera(write, load):
    job = load(scene(write, spp=1), shutter=(0.0, 2.0))[0]
    with warnings.catch_warnings(record=True) as got:
        warnings.simplefilter("always")
        render_job(job, RenderSettings(shutter=(0.0, 2.0), integrator="bdpt"))
    said = [str(w.message) for w in got if issubclass(w.category, SceneWarning)]
    assert len(said) == 1 and "does not blur a moving camera" in said[0], said
