"""Motion blur (n:motion, docs/sampling.md "Motion blur"): where moving things are at a
given time (Scene.surface_info against closed forms), the image as the average over the
shutter (an analytic coverage integral), static things bit-identical to a closed shutter,
determinism across threads, errors, and the bundled scene against its reference."""
from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from test_scenes import render_scene

from raytracer import _core
from raytracer.driver import RenderSettings, build_core_scene, render_job
from raytracer.errors import RtError

ROOT = Path(__file__).resolve().parent.parent
CUBE_OBJ = ROOT / "scenes" / "meshes" / "cube.obj"


def ry(deg: float) -> np.ndarray:
    a = math.radians(deg)
    m = np.eye(4)
    m[0, 0], m[0, 2], m[2, 0], m[2, 2] = math.cos(a), math.sin(a), -math.sin(a), math.cos(a)
    return m


def tr(x, y, z) -> np.ndarray:
    m = np.eye(4)
    m[:3, 3] = (x, y, z)
    return m


def white_scene(core, kinds, opens, closes):
    s = core.Scene()
    s.add_shapes(np.array(kinds, np.int32), np.array([m[:3] for m in opens]), np.zeros(len(kinds), np.int32),
                 None, np.array([m[:3] for m in closes]))
    s.set_materials([_core.Material()])
    s.set_lights([])
    return s


# -- where things are at a time ---------------------------------------------------------
def test_moving_turning_sphere_hits_match_the_closed_form(core):
    """Open at c0, closed at c0 + D turned 90 degrees about y: at fraction u the centre is
    c0 + u D and the sphere has turned 90 u degrees (slerp of one axis is uniform)."""
    c0, D = np.array([0.0, 0.0, 0.0]), np.array([2.0, 0.5, 0.0])
    s = white_scene(core, [0], [tr(*c0)], [tr(*(c0 + D)) @ ry(90)])
    xs, ys = np.array([0.3, -0.2, 1.1, 2.0]), np.array([0.1, 0.4, 0.3, 0.45])
    for u in (0.0, 0.25, 0.5, 0.8, 1.0):
        o = np.stack([xs, ys, np.full(4, 10.0)], 1)
        info = s.surface_info(o, np.tile([0, 0, -1.0], (4, 1)), u)
        c = c0 + u * D
        dx, dy = xs - c[0], ys - c[1]
        inside = dx * dx + dy * dy < 1
        z = c[2] + np.sqrt(np.maximum(0, 1 - dx * dx - dy * dy))
        assert np.array_equal(np.isfinite(info["t"]), inside), u
        np.testing.assert_allclose(info["t"][inside], 10 - z[inside], atol=1e-5)
        p = np.stack([xs, ys, z], 1)[inside]
        np.testing.assert_allclose(info["ng"][inside], p - c, atol=1e-5)
        p_obj = (ry(-90 * u)[:3, :3] @ (p - c).T).T
        np.testing.assert_allclose(info["p_obj"][inside], p_obj, atol=1e-5)


def test_turning_box_corner_is_inside_the_motion_bounds(core):
    """A unit box turning 90 degrees about its centre: half way its corner reaches
    x = sqrt(0.5), beyond both end positions' boxes (x <= 0.5), so the BVH box must hold the
    whole sweep, not just the ends."""
    m0 = tr(-0.5, -0.5, -0.5)
    s = white_scene(core, [1], [m0], [ry(90) @ m0])
    o, d = np.array([[0.7, 0.0, 10.0]]), np.array([[0, 0, -1.0]])
    assert not np.isfinite(s.surface_info(o, d, 0.0)["t"][0])
    assert not np.isfinite(s.surface_info(o, d, 1.0)["t"][0])
    t = s.surface_info(o, d, 0.5)["t"][0]
    # the 45-degree box's edge near the corner: |x| + |z| = sqrt(0.5), so z = sqrt(0.5) - 0.7
    assert abs(t - (10 - (math.sqrt(0.5) - 0.7))) < 1e-5


@pytest.mark.parametrize("mirror", [False, True])
def test_general_affine_ends_are_reproduced_exactly(core, mirror):
    """Sheared, non-uniformly scaled, turned (and mirrored) matrices at open and close: at
    u = 0 and 1 the moving ellipsoid is hit where a static one with that matrix is."""
    rng = np.random.default_rng(7)
    ends = []
    for _ in range(2):
        m = np.eye(4)
        m[:3, :3] = rng.normal(size=(3, 3)) * 0.6 + np.eye(3)
        if (np.linalg.det(m[:3, :3]) < 0) != mirror:   # both ends mirrored, or neither:
            m[:3, 0] *= -1                              # the motion never flattens it
        m[:3, 3] = rng.normal(size=3) * 0.3
        ends.append(m)
    moving = white_scene(core, [0], [ends[0]], [ends[1]])
    o = np.column_stack([rng.uniform(-0.8, 0.8, (64, 2)), np.full(64, 20.0)])
    d = np.tile([0, 0, -1.0], (64, 1))
    for u, m in ((0.0, ends[0]), (1.0, ends[1])):
        still = white_scene(core, [0], [m], [m])
        a, b = moving.surface_info(o, d, u), still.surface_info(o, d, 0.0)
        assert np.isfinite(b["t"]).sum() > 20
        np.testing.assert_allclose(a["t"], b["t"], atol=1e-6)
        hit = np.isfinite(b["t"])
        np.testing.assert_allclose(a["ng"][hit], b["ng"][hit], atol=1e-6)
        np.testing.assert_allclose(a["p_obj"][hit], b["p_obj"][hit], atol=1e-6)


def test_static_and_closed_shutter_times_are_the_open_transform(core):
    m = tr(0.5, 0, 0)
    s = white_scene(core, [0, 0], [m, tr(5, 0, 0)], [m, tr(7, 0, 0)])   # the first does not move
    info = s.surface_info(np.array([[0.5, 0, 10.0], [5, 0, 10.0]]), np.tile([0, 0, -1.0], (2, 1)), 0.0)
    np.testing.assert_allclose(info["t"], [9, 9], atol=1e-6)
    info = s.surface_info(np.array([[0.5, 0, 10.0], [7, 0, 10.0]]), np.tile([0, 0, -1.0], (2, 1)), 1.0)
    np.testing.assert_allclose(info["t"], [9, 9], atol=1e-6)
    assert s.moving_count == 1


def test_per_ray_times_and_bad_times(core):
    s = white_scene(core, [0], [tr(0, 0, 0)], [tr(4, 0, 0)])
    o = np.array([[1.5, 0, 10], [1.5, 0, 10], [1.5, 0, 10]])
    info = s.surface_info(o, np.tile([0, 0, -1.0], (3, 1)), np.array([0.0, 0.25, 0.375]))
    # centre x 0 (missed), 1 (0.5 off centre), 1.5 (straight on)
    np.testing.assert_allclose(info["t"], [np.inf, 10 - math.sqrt(0.75), 9], atol=1e-6)
    with pytest.raises(ValueError, match=r"\[0, 1\]"):
        s.surface_info(o, np.tile([0, 0, -1.0], (3, 1)), 1.5)


def test_mesh_instance_turns_with_embree_motion(core):
    """A unit cube centred on its origin, turning 60 degrees about y over the shutter: at
    fraction u a ray down the z axis meets the face whose normal is Ry(60u) z at
    z = 0.5 / cos(60u) (below 45 degrees)."""
    mesh = core.Mesh.load(str(CUBE_OBJ))
    s = core.Scene()
    m0 = tr(-0.5, -0.5, -0.5)
    s.add_mesh_instances(mesh, m0[None, :3], np.zeros(1, np.int32), (ry(60) @ m0)[None, :3])
    s.set_materials([_core.Material()])
    s.set_lights([])
    for u in (0.0, 0.3, 0.6):
        phi = math.radians(60 * u)
        info = s.surface_info(np.array([[0, 0.1, 10.0]]), np.array([[0, 0, -1.0]]), u)
        np.testing.assert_allclose(info["t"], [10 - 0.5 / math.cos(phi)], atol=2e-4)
        np.testing.assert_allclose(info["ng"][0], [math.sin(phi), 0, math.cos(phi)], atol=2e-4)
        # the surface point in the mesh's own frame: on its +z face (z = 1 before m0)
        assert abs(info["p_obj"][0, 2] - 1.0) < 2e-4


def test_motion_composes_down_the_dag_and_reaches_csg(write, load):
    """A moving parent moves its children; a moving CSG solid moves as one."""
    job = load(write("s.lua", """
        root = gr.node('root')
        arm = gr.node('arm')
        arm:motion{translate = {3, 0, 0}}
        root:add_child(arm)
        ball = gr.sphere('ball')
        ball:motion{translate = {0, 1, 0}}    -- and it rises on its own
        arm:add_child(ball)
        lens = gr.intersection('lens', gr.nh_sphere('a', {0, 0, 0.5}, 1), gr.nh_sphere('b', {0, 0, -0.5}, 1))
        lens:translate(0, -5, 0)
        lens:motion{translate = {0, 0, 2}}
        root:add_child(lens)
        gr.render(root, 'x.png', 4, 4, {0, 0, 10}, {0, 0, -1}, {0, 1, 0}, 50, {0, 0, 0}, {})
    """))[0]
    assert job.flat.moving
    s = build_core_scene(job)
    d = np.array([[0, 0, -1.0]])
    for u in (0.0, 0.5, 1.0):
        info = s.surface_info(np.array([[3 * u, u, 10.0]]), d, u)
        np.testing.assert_allclose(info["t"], [9], atol=1e-5)   # the ball's front at z = 1
        # the lens is where its two spheres overlap: front at z = -0.5 + 1 = 0.5, plus 2u
        info = s.surface_info(np.array([[0, -5, 10.0]]), d, u)
        np.testing.assert_allclose(info["t"], [10 - 0.5 - 2 * u], atol=1e-5)


def test_flatten_gives_close_matrices_only_below_moving_nodes(write, load):
    """One ball reached by two paths, one through a moving arm and one not; a static box
    beside them. Expected matrices are numpy products of the calls as written."""
    job = load(write("s.lua", """
        root = gr.node('root')
        arm = gr.node('arm')
        arm:translate(1, 0, 0)
        arm:motion{rotate = {'z', 30}, translate = {0, 2, 0}}
        arm:scale(2, 2, 2)                    -- after the motion: applies at open and close
        ball = gr.sphere('ball')
        ball:translate(0, 0, -1)
        arm:add_child(ball)
        root:add_child(arm)
        root:add_child(ball)
        box = gr.cube('box')
        root:add_child(box)
        gr.render(root, 'x.png', 4, 4, {0, 0, 10}, {0, 0, -1}, {0, 1, 0}, 50, {0, 0, 0}, {})
    """))[0]
    f = job.flat
    rz = np.eye(4)
    a = math.radians(30)
    rz[:2, :2] = [[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]]
    s2 = np.diag([2.0, 2, 2, 1])
    arm_open = s2 @ tr(1, 0, 0)
    arm_close = s2 @ tr(0, 2, 0) @ rz @ tr(1, 0, 0)
    ball = tr(0, 0, -1)
    want_open = {tuple(np.round((arm_open @ ball)[:3].ravel(), 9)), tuple(np.round(ball[:3].ravel(), 9)),
                 tuple(np.round(np.eye(4)[:3].ravel(), 9))}
    got = [(tuple(np.round(o.ravel(), 9)), tuple(np.round(c.ravel(), 9)))
           for o, c in zip(f.shape_matrices, f.shape_end_matrices)]
    assert {o for o, _ in got} == want_open
    pairs = dict(got)
    np.testing.assert_allclose(np.array(pairs[tuple(np.round((arm_open @ ball)[:3].ravel(), 9))]),
                               (arm_close @ ball)[:3].ravel(), atol=1e-12)
    for static in (ball, np.eye(4)):   # the direct path to the ball, and the box: unmoved
        key = tuple(np.round(static[:3].ravel(), 9))
        assert pairs[key] == key


def test_static_scene_carries_no_close_matrices(write, load):
    job = load(write("s.lua", """
        root = gr.node('root')
        s = gr.sphere('s')
        s:translate(1, 2, 3)
        root:add_child(s)
        gr.render(root, 'x.png', 4, 4, {0, 0, 10}, {0, 0, -1}, {0, 1, 0}, 50, {0, 0, 0}, {})
    """))[0]
    assert job.flat.shape_end_matrices is None and not job.flat.moving
    assert build_core_scene(job).moving_count == 0


# -- images -------------------------------------------------------------------------------
def ortho_scene(motion: str) -> str:
    """A white unit sphere lit only by ambient 1 on black, seen by an orthographic camera
    whose 60x10 film covers x in [-9, 9], y in [-1.5, 1.5] (0.3 units a pixel)."""
    fovy = math.degrees(2 * math.atan(0.15))
    return f"""
        root = gr.node('root')
        s = gr.sphere('s')
        s:set_material(gr.material({{1, 1, 1}}, {{0, 0, 0}}, 1))
        s:translate(-4, 0, 0)
        {motion}
        root:add_child(s)
        gr.render(root, 'x.png', 60, 10, {{0, 0, 10}}, {{0, 0, -10}}, {{0, 1, 0}}, {fovy!r},
                  {{1, 1, 1}}, {{}}, {{background = {{0, 0, 0}}, lens = {{type = 'ortho'}}, spp = 256}})
    """


def coverage(travel: float) -> np.ndarray:
    """Each pixel's mean over its area and the shutter of whether the sphere (centre
    (-4 + travel u, 0), radius 1) covers the point: for a point (x, y) the covered times are
    an interval of u, found in closed form; the pixel area is averaged on a 64x64 grid."""
    g = (np.arange(64) + 0.5) / 64
    out = np.zeros((10, 60))
    for j in range(10):
        y = 1.5 - 0.3 * (j + g)
        for i in range(60):
            x = -9 + 0.3 * (i + g)
            X, Y = np.meshgrid(x, y)
            h = np.sqrt(np.maximum(0, 1 - Y * Y))
            if travel == 0:
                cov = (np.abs(X + 4) < h).astype(float)
            else:   # |x - (-4 + travel u)| < h  <=>  u in ((x + 4 - h) / travel, (x + 4 + h) / travel)
                lo, hi = (X + 4 - h) / travel, (X + 4 + h) / travel
                cov = np.clip(np.minimum(hi, 1) - np.maximum(lo, 0), 0, None)
            out[j, i] = cov.mean()
    return out


@pytest.mark.parametrize("travel", [0.0, 8.0])
def test_moving_sphere_image_is_the_average_over_the_shutter(write, load, travel):
    motion = f"s:motion{{translate = {{{travel}, 0, 0}}}}" if travel else ""
    job = load(write("s.lua", ortho_scene(motion)))[0]
    img = render_job(job, RenderSettings(shutter=(0.0, 1.0))).image.mean(axis=2)
    want = coverage(travel)
    err = np.abs(img - want)
    assert err.mean() < 0.004 and err.max() < 0.04, (err.mean(), err.max())
    if travel:   # and the blur is really there: a streak 8 units long at about a quarter grey
        assert (img[5, 16:44] > 0.1).all() and abs(img[5, 25] - want[5, 25]) < 0.03


STATIC_AND_MOVING = """
    root = gr.node('root')
    still = gr.sphere('still')
    still:set_material(gr.material({0.8, 0.3, 0.2}, {0.5, 0.5, 0.5}, 20))
    still:translate(-3, 0, 0)
    root:add_child(still)
    box = gr.mesh('box', '%s')
    box:set_material(gr.material({0.2, 0.3, 0.8}, {0, 0, 0}, 1))
    box:translate(-3.5, -2.2, -0.5)
    root:add_child(box)
    mover = gr.sphere('mover')
    mover:set_material(gr.material({0.2, 0.8, 0.3}, {0.5, 0.5, 0.5}, 20))
    mover:translate(2, 0, 0)
    mover:motion{translate = {2, 1, 0}, rotate = {{'y', 40}, {'x', 10}}}
    root:add_child(mover)
    gr.render(root, 'x.png', 96, 48, {0, 0, 12}, {0, 0, -1}, {0, 1, 0}, 40, {0.2, 0.2, 0.2},
              {gr.light({-10, 4, 10}, {1, 1, 1}, {1, 0, 0})}, {spp = 16})
"""


def test_static_objects_stay_sharp_bit_for_bit(write, load):
    job = load(write("s.lua", STATIC_AND_MOVING % CUBE_OBJ))[0]
    closed = render_job(job, RenderSettings(shutter=(0.0, 0.0))).image
    opened = render_job(job, RenderSettings(shutter=(0.0, 1.0))).image
    left = slice(0, 40)   # the static sphere and box; the mover sweeps x > 0 only
    assert np.array_equal(closed[:, left], opened[:, left])
    assert (closed[:, left].max(axis=2) > 0.3).sum() > 80, "the static things are in the region compared"
    assert not np.array_equal(closed[:, 48:], opened[:, 48:]), "the mover is blurred"


def test_motion_blur_is_the_same_at_any_thread_count(write, load):
    job = load(write("s.lua", STATIC_AND_MOVING % CUBE_OBJ))[0]
    ref = render_job(job, RenderSettings(shutter=(0.0, 1.0), threads=1)).image
    for t in (2, 3):
        assert np.array_equal(render_job(job, RenderSettings(shutter=(0.0, 1.0), threads=t)).image, ref)


# -- errors -------------------------------------------------------------------------------
ERRORS = [
    ("s:motion{tranlate = {1, 0, 0}}", ["unknown field 'tranlate'", "did you mean 'translate'"]),
    ("s:motion{}", ["at least one of translate, rotate, scale expected"]),
    ("s:motion(3)", ["argument 1 (motion): table expected, got the number 3"]),
    ("s:motion{translate = {1, 0}}", ["argument 1 (motion).translate: 3-tuple expected"]),
    ("s:motion{rotate = {'w', 10}}", ["rotate[1] (axis): x, y or z expected, got 'w'"]),
    ("s:motion{rotate = {'y', 200}}", ["less than 180 degrees in all expected", "got 200"]),
    ("s:motion{rotate = {{'y', 100}, {'x', -90}}}", ["less than 180 degrees", "got 190"]),
    ("s:motion{rotate = {{'y', 10}, 5}}", ["rotate[2]: {axis, degrees} expected, got the number 5"]),
    ("s:motion{rotate = 30}", ["{axis, degrees} or a list of them expected, got the number 30"]),
    ("s:motion{scale = {1, 0, 1}}", ["scale: factors > 0 expected, got {1, 0, 1}"]),
    ("s.motion{translate = {1, 0, 0}}", ["colon"]),
]


@pytest.mark.parametrize("bad,fragments", ERRORS, ids=[e[0] for e in ERRORS])
def test_bad_motion_names_file_and_line(write, load, bad, fragments):
    path = write("bad.lua", "root = gr.node('root')\ns = gr.sphere('s')\n" + bad + "\nroot:add_child(s)\n"
                 "gr.render(root, 'x.png', 4, 4, {0, 0, 5}, {0, 0, -1}, {0, 1, 0}, 50, {0, 0, 0}, {})\n")
    with pytest.raises(RtError) as e:
        load(path)
    msg = str(e.value)
    assert msg.startswith(f"{path}:3: "), msg
    assert "\n" not in msg
    for f in fragments:
        assert f in msg, msg


def test_moving_csg_operand_is_refused(write, load):
    path = write("bad.lua", """root = gr.node('root')
a = gr.sphere('a')
a:motion{translate = {1, 0, 0}}
u = gr.union('u', a, gr.cube('c'))
root:add_child(u)
gr.render(root, 'x.png', 4, 4, {0, 0, 5}, {0, 0, -1}, {0, 1, 0}, 50, {0, 0, 0}, {})
""", dedent=False)
    with pytest.raises(RtError) as e:
        load(path)
    assert str(e.value).startswith(f"{path}:2: ") and "inside the CSG solid 'u'" in str(e.value)


def test_bad_motion_exits_2_without_a_traceback(write):
    path = write("bad.lua", "s = gr.sphere('s')\ns:motion{rotate = {'q', 1}}\n")
    proc = subprocess.run([sys.executable, "-m", "raytracer", str(path), "-o", str(path.with_suffix(".png"))],
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2
    assert proc.stderr.strip().startswith(f"{path}:2: motion: ") and "Traceback" not in proc.stderr


# -- the bundled scene ----------------------------------------------------------------------
@pytest.mark.slow
def test_motion_blur_scene_blurs_the_spinning_cube(tmp_path):
    # The reference comparison is tests/test_scenes.py's, as for every bundled scene.
    out = render_scene("motion_blur", tmp_path / "motion_blur.png")
    # FLIP misses the cube's spin (0.018 with it removed, tests/refs/README.md), so its blur
    # is checked here: the sharpest steps of blue - red across the cube's window are softer
    # than a still cube's (99th percentile 0.22 in the reference, 0.35 without the spin).
    from PIL import Image
    img = np.asarray(Image.open(out).convert("RGB"), dtype=float)[20:60, 90:135] / 255
    steps = np.abs(np.diff(img[..., 2] - img[..., 0], axis=1))
    assert np.percentile(steps, 99) < 0.28


# -- a moving emitter lights from where it is at each sample's time ----------------------
LAMP_SCENE = """
local root = gr.node('root')
local floor = gr.rectangle('floor')
floor:scale(4, 1, 4)
floor:set_material(gr.material{{kd = {{0.8, 0.8, 0.8}}}})
root:add_child(floor)
local lamp_at = gr.node('lamp_at')
lamp_at:translate({x}, 3, 0)
{motion}
root:add_child(lamp_at)
local lamp = gr.{shape}('lamp')
lamp:rotate('x', 180)     -- facing down
lamp:scale(0.4, 0.4, 0.4)
lamp:set_material(gr.material{{kd = {{0, 0, 0}}, emission = {{30, 30, 30}}, light_samples = 4}})
lamp_at:add_child(lamp)
gr.render(root, 'lamp.png', 96, 64, {{0, 1.2, 5}}, {{0, -1.2, -5}}, {{0, 1, 0}}, 40, {{0, 0, 0}}, {{}},
          {{integrator = '{integrator}', max_depth = 2, shutter = {{0, 1}}, background = {{0, 0, 0}}, seed = {seed}}})
"""


def lamp_render(tmp_path, integrator, shape, x, motion, spp, seed=1):
    from raytracer.api import load
    path = tmp_path / f"lamp_{integrator}_{shape}_{x}_{bool(motion)}_{seed}.lua"
    path.write_text(LAMP_SCENE.format(x=x, motion=motion, shape=shape, integrator=integrator, seed=seed))
    job = load(path)[0]
    return render_job(job, RenderSettings(spp=spp)).image


@pytest.mark.slow
@pytest.mark.parametrize("integrator", ["path", "whitted"])
@pytest.mark.parametrize("shape", ["rectangle", "disc", "cube"])
def test_a_moving_emitter_lights_the_floor_as_its_positions_over_the_shutter_do(tmp_path, integrator, shape):
    """A lamp 3 above a floor moves 2 to the right over the shutter. Its light on the floor
    is the average over the shutter of the light of the lamp standing still at each
    position, which 8 still renders at the middles of eighths of the move approximate (the
    floor's light changes smoothly with the lamp's place). Light taken where the lamp is at
    shutter open, as before, left the floor's right half 29% darker and its left half 19%
    brighter than this."""
    moving = lamp_render(tmp_path, integrator, shape, -1.0, "lamp_at:motion{translate = {2, 0, 0}}", 256)
    still = np.mean([lamp_render(tmp_path, integrator, shape, -1.0 + 2 * (k + 0.5) / 8, "", 32, seed=k + 5)
                     for k in range(8)], axis=0)
    at_open = lamp_render(tmp_path, integrator, shape, -1.0, "", 32)
    lum = lambda img: img.mean(axis=2)
    # Column profile of the floor (the lower two thirds of the image), left and right halves.
    rows = slice(22, 64)
    prof_m, prof_s, prof_o = (lum(i)[rows].mean(axis=0) for i in (moving, still, at_open))
    halves = lambda p: np.array([p[:48].mean(), p[48:].mean()])
    hm, hs, ho = halves(prof_m), halves(prof_s), halves(prof_o)
    assert np.all(np.abs(hm / hs - 1) < 0.03), (hm, hs)
    # The check can tell: at open the light is left of where it should be.
    assert ho[1] / hs[1] < 0.85, (ho, hs)
