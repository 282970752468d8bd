"""Keyframe animation (n:keyframes, gr.camera_path; docs/animation.md "Keyframes"): the
curves against hand-computed values (linear, Catmull-Rom, Kochanek-Bartels, ease, slerp and
squad, constant speed), the node's transform at the frame's time, the motion blur following
the curve (the steps, the core's hits between them, the image's centroid on the curve and
not on the chord), determinism, and the errors."""
from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from raytracer.driver import RenderSettings, build_core_scene, render_job
from raytracer.errors import RtError
from raytracer.scene.keyframe_steps import STEPS
from raytracer.scene.keyframes import LinearChannel, PositionChannel, RotationChannel, Style, axis_angle, qdot

P = ((0.0, 0.0, 0.0), (1.0, 2.0, 0.0), (3.0, 2.0, 1.0), (4.0, 0.0, -1.0))
T4 = (0.0, 1.0, 2.0, 3.0)


def close(a, b, tol=1e-12):
    return np.allclose(np.asarray(a, float), np.asarray(b, float), atol=tol, rtol=0)


# -- curves -------------------------------------------------------------------------------
def test_linear_position_at_and_between_keys():
    c = PositionChannel(T4, P, Style("linear"))
    for t, p in zip(T4, P):
        assert close(c.at(t), p)
    assert close(c.at(1.25), (1.5, 2.0, 0.25))
    assert close(c.at(-5), P[0]) and close(c.at(9), P[-1])   # held before the first, after the last


def test_catmull_rom_matches_its_closed_form():
    """Equally spaced keys: the midpoint of segment 1-2 is (-P0 + 9 P1 + 9 P2 - P3) / 16, and
    at s = 1/4 the Catmull-Rom matrix gives (-9 P0 + 111 P1 + 29 P2 - 3 P3) / 128."""
    c = PositionChannel(T4, P, Style("catmull-rom"))
    p = np.array(P)
    for t in T4:
        assert close(c.at(t), P[int(t)])
    assert close(c.at(1.5), (-p[0] + 9 * p[1] + 9 * p[2] - p[3]) / 16)
    assert close(c.at(1.25), (-9 * p[0] + 111 * p[1] + 29 * p[2] - 3 * p[3]) / 128)
    # the first segment's start tangent comes from a phantom key 2 P0 - P1: (P1 - P0)
    h = 1e-6
    assert close((np.array(c.at(h)) - p[0]) / h, p[1] - p[0], 1e-4)


def test_kochanek_bartels_tension_and_bias_by_hand():
    p = np.array(P)
    # tension 1: every tangent is 0, the Hermite blend alone: h01(1/4) = 3/16 - 2/64
    c = PositionChannel(T4, P, Style("kochanek-bartels", tension=1.0))
    assert close(c.at(1.5), (p[1] + p[2]) / 2)
    assert close(c.at(1.25), p[1] + (3 / 16 - 2 / 64) * (p[2] - p[1]))
    # bias 1: the outgoing tangent at P1 is P1 - P0, the incoming one at P2 is P2 - P1, so at
    # s = 1/2 (h00 = h01 = 1/2, h10 = 1/8, h11 = -1/8):
    c = PositionChannel(T4, P, Style("kochanek-bartels", bias=1.0))
    assert close(c.at(1.5), (p[1] + p[2]) / 2 + (p[1] - p[0]) / 8 - (p[2] - p[1]) / 8)
    # continuity -1: ka = 0, kb = 1 (the incoming tangent at a key is the difference after
    # it), kc = 1, kd = 0 (the outgoing one the difference before it): a corner at every key.
    c = PositionChannel(T4, P, Style("kochanek-bartels", continuity=-1.0))
    out1, in2 = p[1] - p[0], p[3] - p[2]
    assert close(c.at(1.5), (p[1] + p[2]) / 2 + out1 / 8 - in2 / 8)
    # zero tension, continuity and bias is Catmull-Rom
    kb = PositionChannel(T4, P, Style("kochanek-bartels"))
    cr = PositionChannel(T4, P, Style("catmull-rom"))
    assert all(close(kb.at(t), cr.at(t)) for t in (0.3, 1.7, 2.2))


def test_unequal_key_spacing_keeps_the_velocity_continuous():
    """Keys at 0, 1, 4: with Kochanek-Bartels' spacing factors the velocity in time is the
    same on both sides of the middle key."""
    c = PositionChannel((0.0, 1.0, 4.0), ((0.0, 0, 0), (1.0, 1, 0), (2.0, 0, 3)), Style("catmull-rom"))
    h = 1e-6
    left = (np.array(c.at(1.0)) - np.array(c.at(1.0 - h))) / h
    right = (np.array(c.at(1.0 + h)) - np.array(c.at(1.0))) / h
    assert close(left, right, 1e-4)


def test_two_keys_give_a_straight_line_at_constant_speed():
    c = PositionChannel((0.0, 2.0), ((0.0, 0, 0), (4.0, 2, 0)), Style("catmull-rom"))
    assert close(c.at(0.5), (1.0, 0.5, 0)) and close(c.at(1.5), (3.0, 1.5, 0))


def test_ease_slows_each_segment_at_its_keys():
    c = PositionChannel((0.0, 1.0), ((0.0, 0, 0), (1.0, 0, 0)), Style("linear", ease=True))
    assert close(c.at(0.25), ((1 - math.cos(math.pi / 4)) / 2, 0, 0))
    assert close(c.at(0.5), (0.5, 0, 0))
    s = LinearChannel((0.0, 1.0), ((1.0, 1, 1), (3.0, 1, 1)), Style("linear", ease=True))
    assert close(s.at(0.25), (1 + 2 * (1 - math.cos(math.pi / 4)) / 2, 1, 1))


def test_slerp_is_unit_and_turns_at_a_constant_rate():
    axis = (1.0, 1.0, 0.0)
    r = RotationChannel((0.0, 1.0), (axis_angle(axis, 0), axis_angle(axis, 120)), Style("linear"))
    qs = [r.at(k / 8) for k in range(9)]
    for q in qs:
        assert abs(qdot(q, q) - 1) < 1e-12
    steps = [2 * math.degrees(math.acos(min(1, abs(qdot(a, b))))) for a, b in zip(qs, qs[1:])]
    assert close(steps, [15.0] * 8, 1e-9)
    assert close(r.at(0.25), axis_angle(axis, 30))


def test_quaternions_are_normalised_and_turn_the_short_way():
    r = RotationChannel((0.0, 1.0), ((2.0, 0, 0, 0), (0.0, 0, 0, -3.0)), Style("linear"))   # 0 and 180 about z
    assert close(r.at(0.0), (1, 0, 0, 0))
    q = r.at(0.5)
    assert abs(qdot(q, q) - 1) < 1e-12 and abs(2 * math.degrees(math.acos(abs(q[0]))) - 90) < 1e-9
    # 0 then 270 degrees about y: the short way is -90, so half way is -45
    r = RotationChannel((0.0, 1.0), (axis_angle((0, 1, 0), 0), axis_angle((0, 1, 0), 270)), Style("linear"))
    assert close(r.at(0.5), axis_angle((0, 1, 0), -45))


def test_squad_passes_the_keys_and_is_uniform_for_uniform_keys():
    """Keys 0, 30, 60, 90 degrees about one axis, one a second: squad's inner quaternions
    equal the keys (the logs cancel), so it turns exactly 30 degrees a second."""
    z = (0.0, 0.0, 1.0)
    r = RotationChannel(T4, tuple(axis_angle(z, 30 * k) for k in range(4)), Style("catmull-rom"))
    for t in (0.0, 0.4, 1.0, 1.5, 2.75, 3.0):
        assert close(r.at(t), axis_angle(z, 30 * t), 1e-12)
    # an uneven set stays unit and hits every key
    keys = (axis_angle((1, 0, 0), 0), axis_angle((0, 1, 0), 70), axis_angle((1, 1, 1), 20), axis_angle((0, 0, 1), 90))
    r = RotationChannel(T4, keys, Style("catmull-rom"))
    for t in T4:
        assert abs(abs(qdot(r.at(t), keys[int(t)])) - 1) < 1e-12
    for t in np.linspace(0, 3, 31):
        q = r.at(float(t))
        assert abs(qdot(q, q) - 1) < 1e-12


def test_constant_speed_covers_equal_distances_in_equal_times():
    style = Style("catmull-rom", constant_speed=True)
    pts = ((0.0, 0, 0), (0.5, 1, 0), (4.0, 1.5, 0), (4.5, 0, 2))
    c = PositionChannel(T4, pts, style)
    xs = np.array([c.at(3 * k / 600) for k in range(601)])
    d = np.linalg.norm(np.diff(xs, axis=0), axis=1)
    assert d.std() / d.mean() < 1e-4, d.std() / d.mean()
    assert abs(d.sum() - c.length()) < 1e-4 * c.length()
    assert close(xs[0], pts[0]) and close(xs[-1], pts[-1], 1e-9)
    plain = PositionChannel(T4, pts, Style("catmull-rom"))
    p = np.array([plain.at(3 * k / 600) for k in range(601)])
    dp = np.linalg.norm(np.diff(p, axis=0), axis=1)
    assert dp.std() / dp.mean() > 0.1   # the keys' own timing is far from constant speed
    # the path is the same curve: every constant-speed point lies on the plain one
    dense = np.array([plain.at(3 * k / 20000) for k in range(20001)])
    gaps = [np.min(np.linalg.norm(dense - x, axis=1)) for x in xs[::37]]
    assert max(gaps) < 2e-3


# -- scripts ------------------------------------------------------------------------------
SCENE = """
root = gr.node('root')
s = gr.sphere('s')
s:set_material(gr.material({{1, 1, 1}}, {{0, 0, 0}}, 1))
{body}
root:add_child(s)
gr.render(root, 'x.png', 8, 8, {{0, 0, 10}}, {{0, 0, -1}}, {{0, 1, 0}}, 50, {{1, 1, 1}}, {{}}{options})
"""


def scene(write, body: str, options: str = "", name: str = "k.lua"):
    return write(name, SCENE.format(body=body, options=options), dedent=False)


def rot(axis, degrees) -> np.ndarray:
    w, x, y, z = axis_angle(axis, degrees)
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def test_the_node_is_at_its_transform_at_the_frames_time(write, load):
    """frame 13 at 24 fps is t = 0.5 s: half way along each linear channel; the scale before
    n:keyframes applies first, the translation after it last."""
    path = scene(write, """
s:scale(0.5, 0.5, 0.5)
s:keyframes{ {0, translate = {0, 0, 0}, rotate = {axis = {0, 0, 1}, angle = 0}, scale = {1, 1, 1}},
             {1, translate = {2, 4, 0}, rotate = {axis = {0, 0, 1}, angle = 90}, scale = {3, 1, 1}},
             interpolation = 'linear' }
s:translate(0, 0, -1)
""")
    m = load(path, frame=13, fps=24)[0].flat.shape_matrices[0]
    want = np.zeros((3, 4))
    want[:, :3] = rot((0, 0, 1), 45) @ np.diag([2.0, 1, 1]) @ np.diag([0.5, 0.5, 0.5])
    want[:, 3] = (1, 2, -1)
    assert close(m, want, 1e-12)
    assert not load(path, frame=13, fps=24)[0].flat.moving   # the shutter is closed


def test_camera_path_places_the_camera(write, load):
    path = write("c.lua", """
s = gr.sphere('s')
local eye, view, up = gr.camera_path{ {0, eye = {0, 0, 10}, view = {0, 0, -1}, up = {0, 1, 0}},
                                      {2, eye = {10, 0, 0}, view = {-1, 0, 0}, up = {0, 1, 0}},
                                      interpolation = 'linear' }
gr.render(s, 'x.png', 8, 8, eye, view, up, 50, {1, 1, 1}, {})
""", dedent=False)
    for frame, eye, view in ((1, (0, 0, 10), (0, 0, -1)), (25, (5, 0, 5), (-1 / math.sqrt(2), 0, -1 / math.sqrt(2))),
                             (49, (10, 0, 0), (-1, 0, 0))):
        job = load(path, frame=frame, fps=24)[0]
        assert close(job.eye, eye, 1e-12) and close(job.view, view, 1e-12) and close(job.up, (0, 1, 0), 1e-12)


# -- motion blur along the curve -----------------------------------------------------------
ARC = """
s:keyframes{ {0, translate = {-4, 0, 0}}, {1, translate = {0, 4, 0}}, {2, translate = {4, 0, 0}},
             interpolation = 'linear' }
"""


def test_the_steps_lie_on_the_curve(write, load):
    path = scene(write, ARC)
    job = load(path, frame=13, fps=24, shutter=(0.0, 1.0))[0]   # t = 0.5 .. 1.5
    rows, steps = job.flat.shape_steps
    assert list(rows) == [0] and steps.shape == (1, STEPS, 3, 4)
    ts = [0.5 + k / STEPS for k in range(STEPS + 1)]
    centres = np.vstack([job.flat.shape_matrices[0][:, 3], steps[0, :, :, 3]])
    want = [(-4 + 4 * t, 4 * t, 0) if t <= 1 else (4 * (t - 1), 4 - 4 * (t - 1), 0) for t in ts]
    assert close(centres, want, 1e-12)


def test_the_core_moves_along_the_steps_not_the_chord(write, load):
    """Shutter 0.5 .. 1.5 s: at the middle of the shutter the sphere is at the key (0, 4),
    not on the chord's midpoint (0, 2); a quarter in, half way up the first leg."""
    job = load(scene(write, ARC), frame=13, fps=24, shutter=(0.0, 1.0))[0]
    s = build_core_scene(job)
    d = np.array([[0, 0, -1.0]])
    for u, (x, y) in ((0.5, (0, 4)), (0.25, (-1, 3)), (0.0, (-2, 2)), (1.0, (2, 2)), (0.75, (1, 3))):
        info = s.surface_info(np.array([[x, y, 10.0]]), d, u)
        assert abs(info["t"][0] - 9) < 1e-5, (u, info["t"])


def test_a_keyframed_mesh_follows_the_curve(write, load):
    path = write("m.lua", f"""
m = gr.mesh('m', '{(Path(__file__).parent.parent / 'scenes/meshes/cube.obj').as_posix()}')
m:translate(-0.5, -0.5, -0.5)
m:keyframes{{ {{0, translate = {{-4, 0, 0}}}}, {{1, translate = {{0, 4, 0}}}}, {{2, translate = {{4, 0, 0}}}},
             interpolation = 'linear' }}
gr.render(m, 'x.png', 8, 8, {{0, 0, 10}}, {{0, 0, -1}}, {{0, 1, 0}}, 50, {{1, 1, 1}}, {{}})
""", dedent=False)
    job = load(path, frame=13, fps=24, shutter=(0.0, 1.0))[0]
    assert job.flat.mesh_groups[0].steps is not None
    s = build_core_scene(job)
    for u, (x, y) in ((0.5, (0, 4)), (0.25, (-1, 3)), (0.75, (1, 3))):
        info = s.surface_info(np.array([[x, y, 10.0]]), np.array([[0, 0, -1.0]]), u)
        assert abs(info["t"][0] - 9.5) < 1e-4, (u, info["t"])


ORTHO = """
root = gr.node('root')
s = gr.sphere('s')
s:set_material(gr.material({{1, 1, 1}}, {{0, 0, 0}}, 1))
s:scale(0.5, 0.5, 0.5)
s:keyframes{{ {keys}, interpolation = 'catmull-rom' }}
root:add_child(s)
gr.render(root, 'x.png', 96, 64, {{0, 1.5, 10}}, {{0, 0, -10}}, {{0, 1, 0}}, {fovy!r}, {{1, 1, 1}}, {{}},
          {{background = {{0, 0, 0}}, lens = {{type = 'ortho'}}, spp = 64, shutter = {{0, 2}}}})
"""


def test_the_blur_centroid_lies_on_the_curve_not_the_chord(write, load):
    """A ball going round a half circle of radius 3 (keys every 45 degrees, Catmull-Rom),
    lit by ambient 1 only, seen through an orthographic camera over a 2 s shutter: every
    time's image is a disc of the same area centred on the ball, so the blurred image's
    centroid is the mean of the curve's points over the shutter, which is inside the arc
    (y about 1.9), far from the chord between the ends (y = 0)."""
    fovy = math.degrees(2 * math.atan(64 * 0.125 / 2 / 10))   # 0.125 units a pixel
    keys = ", ".join(f"{{{k * 0.25}, translate = {{{-3 * math.cos(math.pi * k / 8)!r}, "
                     f"{3 * math.sin(math.pi * k / 8)!r}, 0}}}}" for k in range(9))
    job = load(write("o.lua", ORTHO.format(keys=keys, fovy=fovy), dedent=False))[0]
    img = render_job(job, RenderSettings(shutter=(0.0, 2.0))).image.mean(axis=2)
    ys, xs = np.mgrid[0:64, 0:96]
    wx, wy = -6 + 0.125 * (xs + 0.5), 1.5 + 4 - 0.125 * (ys + 0.5)
    cx, cy = (img * wx).sum() / img.sum(), (img * wy).sum() / img.sum()
    from raytracer.scene.keyframes import PositionChannel, Style
    ts = [k * 0.25 for k in range(9)]
    pts = tuple((-3 * math.cos(math.pi * k / 8), 3 * math.sin(math.pi * k / 8), 0.0) for k in range(9))
    curve = PositionChannel(tuple(ts), pts, Style("catmull-rom"))
    mean = np.mean([curve.at(2 * (k + 0.5) / 4000) for k in range(4000)], axis=0)
    assert mean[1] > 1.8   # the arc's mean point: about 6 / pi
    assert abs(cx - mean[0]) < 0.03 and abs(cy - mean[1]) < 0.03, (cx, cy, mean)
    # and the image is a streak along the arc: lit at its top, dark at the chord's midpoint
    top = img[int((5.5 - 3) / 0.125), 48]
    middle = img[int((5.5 - 0) / 0.125) - 2, 48]
    assert top > 0.05 and middle == 0


def test_keyframed_blur_is_the_same_at_any_thread_count(write, load):
    job = load(scene(write, ARC, ", {spp = 8, shutter = {0, 0.5}}"), frame=13, fps=24)[0]
    ref = render_job(job, RenderSettings(threads=1)).image
    assert np.array_equal(render_job(job, RenderSettings(threads=2)).image, ref)
    again = load(scene(write, ARC, ", {spp = 8, shutter = {0, 0.5}}", name="k2.lua"), frame=13, fps=24)[0]
    assert np.array_equal(render_job(again, RenderSettings(threads=3)).image, ref)


def test_a_render_with_another_shutter_than_loaded_is_refused(write, load):
    job = load(scene(write, ARC), frame=13, fps=24)[0]
    with pytest.raises(RtError, match="made for the shutter 0,0 but renders with 0,1"):
        render_job(job, RenderSettings(shutter=(0.0, 1.0)))


def test_motion_and_keyframes_on_one_path_are_refused(write, load):
    path = write("mk.lua", """root = gr.node('root')
root:motion{translate = {1, 0, 0}}
s = gr.sphere('s')
s:keyframes{ {0, translate = {0, 0, 0}}, {1, translate = {1, 0, 0}} }
root:add_child(s)
gr.render(root, 'x.png', 4, 4, {0, 0, 5}, {0, 0, -1}, {0, 1, 0}, 50, {0, 0, 0}, {}, {shutter = {0, 0.1}})
""", dedent=False)
    with pytest.raises(RtError) as e:
        load(path)
    assert str(e.value).startswith(f"{path}:3: ") and "both by n:keyframes and by n:motion" in str(e.value)


# -- errors -------------------------------------------------------------------------------
ERRORS = [
    ("s:keyframes{ {1, translate = {0, 0, 0}}, {0.5, translate = {1, 0, 0}} }",
     "key 2: times increasing from key to key expected, got 0.5 after 1"),
    ("s:keyframes{ {translate = {0, 0, 0}} }", "key 1: a time expected as its first value"),
    ("s:keyframes{ {0, rotate = {axis = {0, 1, 0}, angle = 10}, quat = {1, 0, 0, 0}} }",
     "key 1: rotate or quat expected, not both"),
    ("s:keyframes{ {0, tranlate = {0, 0, 0}} }", "unknown field 'tranlate' (did you mean 'translate'?)"),
    ("s:keyframes{ {0} }", "key 1: at least one of translate, rotate, quat, scale expected"),
    ("s:keyframes{ {0, scale = {1, 0, 1}} }", "key 1.scale: factors > 0 expected, got {1, 0, 1}"),
    ("s:keyframes{ {0, quat = {0, 0, 0, 0}} }", "key 1.quat: a non-zero quaternion"),
    ("s:keyframes{ {0, rotate = {axis = {0, 0, 0}, angle = 5}} }", "rotate.axis: a non-zero direction expected"),
    ("s:keyframes{ {0, rotate = {axis = {0, 1, 0}}} }", "rotate: {axis = {x, y, z}, angle = degrees} expected"),
    ("s:keyframes{ {0, translate = {0, 0}} }", "key 1.translate: 3-tuple expected"),
    ("s:keyframes{ {0, translate = {0, 0, 0}}, interpolation = 'cubic' }",
     "interpolation: one of 'linear', 'catmull-rom', 'kochanek-bartels' expected, got 'cubic'"),
    ("s:keyframes{ {0, translate = {0, 0, 0}}, tension = 0.5 }", "tension: only with interpolation = 'kochanek-bartels'"),
    ("s:keyframes{ {0, translate = {0, 0, 0}}, interpolation = 'kochanek-bartels', bias = 2 }",
     "bias: a number from -1 to 1 expected, got 2"),
    ("s:keyframes{ {0, translate = {0, 0, 0}}, ease = 1 }", "ease: true or false expected, got the number 1"),
    ("s:keyframes{}", "at least one key expected"),
    ("s:keyframes(3)", "a table of keys expected, got the number 3"),
    ("s:keyframes{ {0, translate = {0, 0, 0}} }; s:keyframes{ {0, translate = {0, 0, 0}} }", "has keyframes already"),
    ("s:motion{translate = {1, 0, 0}}; s:keyframes{ {0, translate = {0, 0, 0}} }", "moves by n:motion"),
    ("s:keyframes{ {0, translate = {0, 0, 0}} }; s:motion{translate = {1, 0, 0}}", "keyframes or by n:motion"),
    ("s.keyframes{ {0, translate = {0, 0, 0}} }", "colon"),
    ("gr.camera_path{ {0, eye = {0, 0, 1}, view = {0, 0, -1}} }", "key 1: eye, view and up expected, missing up"),
    ("gr.camera_path{ {0, eye = {0, 0, 1}, view = {0, 1, 0}, up = {0, 2, 0}} }",
     "key 1.up: a direction not parallel to the view expected"),
    ("gr.camera_path{ {1, eye = {0, 0, 1}, view = {0, 0, -1}, up = {0, 1, 0}},"
     " {1, eye = {0, 0, 1}, view = {0, 0, -1}, up = {0, 1, 0}} }", "key 2: times increasing"),
]


@pytest.mark.parametrize("bad,fragment", ERRORS, ids=[e[0][:60] for e in ERRORS])
def test_bad_keys_name_file_and_line(write, load, bad, fragment):
    path = write("bad.lua", "root = gr.node('root')\ns = gr.sphere('s')\n" + bad + "\nroot:add_child(s)\n"
                 "gr.render(root, 'x.png', 4, 4, {0, 0, 5}, {0, 0, -1}, {0, 1, 0}, 50, {0, 0, 0}, {})\n",
                 dedent=False)
    with pytest.raises(RtError) as e:
        load(path)
    msg = str(e.value)
    assert msg.startswith(f"{path}:3: ") and "\n" not in msg, msg
    assert fragment in msg, msg


def test_bad_keys_exit_2_without_a_traceback(write):
    path = write("bad.lua", "s = gr.sphere('s')\ns:keyframes{ {1, translate = {0, 0, 0}}, {0, scale = {1, 1, 1}} }\n",
                 dedent=False)
    proc = subprocess.run([sys.executable, "-m", "raytracer", str(path), "-o", str(path.with_suffix(".png"))],
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2
    assert proc.stderr.strip().startswith(f"{path}:2: keyframes: ") and "Traceback" not in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1


def test_a_keyframed_turn_keeps_the_box_inside_its_bounds(write, load):
    """A unit box turning 0 to 90 degrees about y over the shutter, by keys (32 segments):
    half way its corner reaches x = sqrt(0.5), beyond both end positions' boxes, so the
    bounds of the many-segment motion must hold the sweep (as n:motion's test)."""
    path = write("b.lua", """
b = gr.cube('b')
b:translate(-0.5, -0.5, -0.5)
b:keyframes{ {0, rotate = {axis = {0, 1, 0}, angle = 0}}, {1, rotate = {axis = {0, 1, 0}, angle = 90}},
             interpolation = 'linear' }
gr.render(b, 'x.png', 4, 4, {0, 0, 5}, {0, 0, -1}, {0, 1, 0}, 50, {0, 0, 0}, {}, {shutter = {0, 1}})
""", dedent=False)
    s = build_core_scene(load(path)[0])
    o, d = np.array([[0.7, 0.0, 10.0]]), np.array([[0, 0, -1.0]])
    assert not np.isfinite(s.surface_info(o, d, 0.0)["t"][0])
    assert not np.isfinite(s.surface_info(o, d, 1.0)["t"][0])
    t = s.surface_info(o, d, 0.5)["t"][0]
    assert abs(t - (10 - (math.sqrt(0.5) - 0.7))) < 1e-5


# -- the bundled animation ----------------------------------------------------------------
def test_the_keyframes_animation_matches_its_reference():
    """Frame 30 of 48 of scenes/animation/keyframes.lua (the ball blurred along its loop by
    the right-hand post, the die part way through a tumble) against
    tests/refs/keyframes-30of48.png; frames 29 and 31 are over the threshold (0.038, 0.041),
    so the reference pins the frame's time down."""
    import raytracer
    from raytracer.regress import assert_image_matches, compare
    scene = Path(__file__).resolve().parent.parent / "scenes" / "animation" / "keyframes.lua"
    ref = Path(__file__).resolve().parent / "refs" / "keyframes-30of48.png"
    assert_image_matches(raytracer.render(scene, frame=30, frames=48, size=(160, 100)), ref, flip=0.02)
    assert compare(ref, raytracer.render(scene, frame=31, frames=48, size=(160, 100))).flip > 0.02


def test_the_keyframes_animation_renders_with_frames(tmp_path):
    scene = Path(__file__).resolve().parent.parent / "scenes" / "animation" / "keyframes.lua"
    proc = subprocess.run([sys.executable, "-m", "raytracer", str(scene), "--frames", "1-3", "--size", "32x20",
                           "--spp", "2", "-q", "-o", str(tmp_path / "k_%04d.png")], capture_output=True, text=True,
                          timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["k_0001.png", "k_0002.png", "k_0003.png"]


def test_a_render_that_draws_no_keyframed_node_takes_any_shutter(write, load):
    path = write("u.lua", """
s = gr.sphere('s')
other = gr.sphere('other')
other:keyframes{ {0, translate = {0, 0, 0}}, {1, translate = {1, 0, 0}} }
gr.render(s, 'x.png', 4, 4, {0, 0, 5}, {0, 0, -1}, {0, 1, 0}, 50, {0, 0, 0}, {})
""", dedent=False)
    job = load(path)[0]
    assert job.flat.keyframe_shutter is None
    render_job(job, RenderSettings(shutter=(0.0, 1.0), spp=1))
