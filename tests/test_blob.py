"""gr.blob (metaballs) through the core, against the field evaluated here in numpy: the
first root along each ray found by dense sampling and bisection of the Wyvill sum, the
normal from the field's numerical gradient; and the Lua constructor's checks."""

from __future__ import annotations

import numpy as np
import pytest
from shading_helpers import material

from raytracer import _core
from raytracer.errors import RtError

BLOB = _core.ShapeKind.blob


def field(balls: np.ndarray, p: np.ndarray) -> np.ndarray:
    """The Wyvill sum at points p (..., 3) for balls (B, 5): x, y, z, radius, strength."""
    r2 = ((p[..., None, :] - balls[:, :3]) ** 2).sum(-1) / balls[:, 3] ** 2
    return (balls[:, 4] * np.clip(1 - r2, 0, None) ** 3).sum(-1)


def first_root(balls, threshold, o, d, t_far=20.0, steps=20000) -> float:
    """The first t > 0 where field(o + t d) reaches threshold: sampled, then bisected."""
    t = np.linspace(1e-6, t_far, steps)
    f = field(balls, o + t[:, None] * d) - threshold
    above = np.nonzero(f > 0)[0]
    if not len(above):
        return np.inf
    lo, hi = t[above[0] - 1], t[above[0]]
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        if field(balls, o + mid * d) > threshold:
            hi = mid
        else:
            lo = mid
    return 0.5 * (lo + hi)


def entries(balls) -> np.ndarray:
    """Point balls (B, 5) as the core's entries (B, 8): both ends at the centre."""
    b = np.asarray(balls, float)
    return np.concatenate([b[:, :3], b[:, :3], b[:, 3:]], axis=1)


def blob_params(balls, threshold) -> np.ndarray:
    return np.concatenate([[len(balls), threshold], entries(balls).ravel()])


def blob_scene(balls, threshold, matrix=None, copies=1, params=None):
    s = _core.Scene()
    params = blob_params(balls, threshold) if params is None else params
    m = (np.eye(4) if matrix is None else np.asarray(matrix, float))[:3]
    s.add_shapes(np.full(copies, BLOB, np.int32), np.repeat(m[None], copies, 0), np.zeros(copies, np.int32),
                 params, None, np.zeros(copies, np.int64))
    s.set_materials([material(kd=(1, 1, 1))])
    s.commit()
    return s


BALLS = np.array([[-0.8, 0, 0, 1.0, 1.0], [0.8, 0.2, 0, 1.0, 1.0], [0, 1.0, 0.3, 0.8, 1.0],
                  [0.2, 0.1, 0.6, 0.5, -0.8]])
THRESHOLD = 0.3


def random_rays(n, seed):
    rng = np.random.default_rng(seed)
    o = rng.normal(size=(n, 3))
    o = 6 * o / np.linalg.norm(o, axis=1, keepdims=True)
    target = rng.uniform(-1.2, 1.2, size=(n, 3))
    d = target - o
    return o, d / np.linalg.norm(d, axis=1, keepdims=True)


def test_hits_are_the_first_root_of_the_summed_field():
    o, d = random_rays(300, 1)
    t, n, mat = blob_scene(BALLS, THRESHOLD).intersect(o, d)
    expect = np.array([first_root(BALLS, THRESHOLD, o[i], d[i]) for i in range(len(o))])
    assert np.isfinite(expect).sum() > 100, "many of the rays should hit"
    np.testing.assert_array_equal(np.isfinite(t), np.isfinite(expect))
    hit = np.isfinite(expect)
    np.testing.assert_allclose(t[hit], expect[hit], atol=1e-6)
    assert (mat[hit] == 0).all()


def test_normal_is_the_field_gradient_facing_the_ray():
    o, d = random_rays(200, 2)
    t, n, _ = blob_scene(BALLS, THRESHOLD).intersect(o, d)
    hit = np.isfinite(t)
    p = o[hit] + t[hit, None] * d[hit]
    h = 1e-6
    grad = np.stack([(field(BALLS, p + h * e) - field(BALLS, p - h * e)) / (2 * h) for e in np.eye(3)], axis=1)
    expect = -grad / np.linalg.norm(grad, axis=1, keepdims=True)
    expect *= np.where(np.einsum("ij,ij->i", expect, d[hit]) > 0, -1, 1)[:, None]
    got = n[hit] / np.linalg.norm(n[hit], axis=1, keepdims=True)
    np.testing.assert_allclose(got, expect, atol=1e-5)


def test_one_ball_is_the_sphere_its_field_says():
    """(1 - r^2/R^2)^3 = T/s: a sphere of radius R sqrt(1 - (T/s)^(1/3)); grazing rays too."""
    R, s, T = 1.5, 2.0, 0.4
    rho = R * np.sqrt(1 - (T / s) ** (1 / 3))
    # Rays along -z at heights up to just inside the silhouette: t = 10 - sqrt(rho^2 - y^2).
    y = rho * np.concatenate([np.linspace(0, 0.999, 50), [0.99999, 0.9999999]])
    o = np.stack([np.zeros_like(y), y, np.full_like(y, 10.0)], axis=1)
    d = np.tile([0.0, 0, -1], (len(y), 1))
    t, _, _ = blob_scene(np.array([[0, 0, 0, R, s]]), T).intersect(o, d)
    expect = 10 - np.sqrt(rho**2 - y**2)
    # Embree returns t in float32 (an ulp of 1e-6 at 10); at the last two, a few 1e-7 of the
    # radius from the silhouette, the entry and exit roots nearly coincide and a double
    # root's position is only as good as the square root of the field's rounding.
    np.testing.assert_allclose(t[:50], expect[:50], atol=3e-6)
    np.testing.assert_allclose(t[50:], expect[50:], atol=1e-4)
    miss, _, _ = blob_scene(np.array([[0, 0, 0, R, s]]), T).intersect(o[:1] + [0, 1.000001 * rho, 0], d[:1])
    assert np.isinf(miss[0])


def test_a_thin_neck_between_two_balls_is_not_missed():
    """Two balls just far enough apart that the merged surface has a neck a few thousandths
    wide: rays across it, side on, hit where numpy's dense sampling does."""
    balls = np.array([[-0.5, 0, 0, 1.0, 1.0], [0.5, 0, 0, 1.0, 1.0]])
    T = 2 * (1 - 0.25) ** 3 * 0.9999   # the field at the midpoint is just above T
    o = np.array([[0.0, y, 5.0] for y in np.linspace(-0.02, 0.02, 21)])
    d = np.tile([0.0, 0, -1], (len(o), 1))
    t, _, _ = blob_scene(balls, T).intersect(o, d)
    expect = np.array([first_root(balls, T, o[i], d[i], steps=200001) for i in range(len(o))])
    assert np.isfinite(expect).sum() >= 3
    np.testing.assert_array_equal(np.isfinite(t), np.isfinite(expect))
    np.testing.assert_allclose(t[np.isfinite(t)], expect[np.isfinite(expect)], atol=1e-6)


def test_instances_share_one_parameter_run_and_move_with_their_matrix():
    m = np.eye(4)
    m[:3, 3] = [3, 0, 0]
    o, d = np.array([[3.0, 0.1, 6]]), np.array([[0.0, 0, -1]])
    t, _, _ = blob_scene(BALLS, THRESHOLD, m, copies=3).intersect(o, d)
    assert np.isclose(t[0], first_root(BALLS, THRESHOLD, o[0] - [3, 0, 0], d[0]), atol=1e-6)


@pytest.mark.parametrize("args, message", [
    ("{}, 0.5", "argument 2 (balls {{x, y, z, radius, strength}, ...}): a non-empty list expected"),
    ("{{0, 0, 0, 0, 1}}, 0.5", "ball 1: radius (4th number) > 0 expected, got 0"),
    ("{{0, 0, 0, 1}}, 0.5", "ball 1: 5-tuple expected"),
    ("{{0, 0, 0, 1, -1}}, 0.5", "at least one ball of positive strength expected"),
    ("{{0, 0, 0, 1, 1}}, 0", "argument 3 (threshold): positive number expected, got 0"),
    ("{{0, 0, 0, 1, 1}}", "argument 3 (threshold): number expected, got nil"),
])
def test_bad_blobs_name_the_line_and_what_was_wrong(write, load, args, message):
    p = write("bad.lua", f"local r = gr.node('r')\nlocal b = gr.blob('b', {args})\n")
    with pytest.raises(RtError) as e:
        load(p)
    assert e.value.line == 2 and message in e.value.message, str(e.value)


def segment_field(segs: np.ndarray, p: np.ndarray) -> np.ndarray:
    """The Wyvill sum at points p (..., 3) for entries (S, 8): a, b, radius, strength."""
    a, b = segs[:, :3], segs[:, 3:6]
    ab = b - a
    l2 = np.maximum((ab * ab).sum(-1), 1e-300)
    s = np.clip(((p[..., None, :] - a) * ab).sum(-1) / l2, 0, 1)
    near = a + s[..., None] * ab
    r2 = ((p[..., None, :] - near) ** 2).sum(-1) / segs[:, 6] ** 2
    return (segs[:, 7] * np.clip(1 - r2, 0, None) ** 3).sum(-1)


def segment_scene(segs, threshold):
    return blob_scene(None, threshold, params=np.concatenate([[len(segs), threshold], np.asarray(segs, float).ravel()]))


def test_one_segment_is_the_capsule_its_field_says():
    """A segment alone: r < R sqrt(1 - (T/s)^(1/3)) around it, a capsule. Rays across its
    middle, into its rounded ends, and straight along its axis (where r^2 along the ray is
    constant: no root of a quadratic marks the reach) hit the capsule's closed form."""
    R, st, T = 1.0, 1.0, 0.3
    rho = R * np.sqrt(1 - (T / st) ** (1 / 3))
    seg = np.array([[-1.5, 0, 0, 1.5, 0, 0, R, st]])
    x = np.linspace(-1.4, 1.4, 15)
    o = np.stack([x, np.full_like(x, 0.2), np.full_like(x, 6.0)], axis=1)   # across the middle
    t, n, _ = segment_scene(seg, T).intersect(o, np.tile([0.0, 0, -1], (len(x), 1)))
    np.testing.assert_allclose(t, 6 - np.sqrt(rho**2 - 0.2**2), atol=2e-6)
    np.testing.assert_allclose(n[:, 1:] / np.linalg.norm(n[:, 1:], axis=1, keepdims=True),
                               np.tile([0.2, np.sqrt(rho**2 - 0.04)], (len(x), 1)) / rho, atol=1e-6)
    # along the axis from +x: into the end cap at x = 1.5 + rho; and from inside its reach
    # but parallel to the axis at y = 0.1
    o = np.array([[9.0, 0, 0], [9.0, 0.1, 0]])
    t, _, _ = segment_scene(seg, T).intersect(o, np.tile([-1.0, 0, 0], (2, 1)))
    np.testing.assert_allclose(t, [9 - 1.5 - rho, 9 - 1.5 - np.sqrt(rho**2 - 0.01)], atol=2e-6)
    # into the rounded end at 45 degrees in the xy plane, straight at the end's centre
    u = np.array([np.sqrt(0.5), np.sqrt(0.5), 0])
    t, _, _ = segment_scene(seg, T).intersect((np.array([1.5, 0, 0]) + (rho + 5) * u)[None], -u[None])
    np.testing.assert_allclose(t, [5.0], atol=2e-6)


def test_segments_and_balls_sum_their_fields():
    """A branching skeleton (two segments meeting at a ball, one at a slant) against numpy's
    first root of the summed field, along random rays: hits and normals."""
    segs = np.array([[-1.2, -0.5, 0, 0, 0.3, 0, 0.7, 1.0], [0, 0.3, 0, 1.1, -0.2, 0.4, 0.6, 1.0],
                     [0, 0.3, 0, 0, 0.3, 0, 0.8, 0.7], [0.3, 0.9, -0.3, 0.3, 0.9, 0.6, 0.5, -0.6]])
    o, d = random_rays(300, 4)
    t, n, _ = segment_scene(segs, THRESHOLD).intersect(o, d)

    def root(i):
        ts = np.linspace(1e-6, 20, 20000)
        f = segment_field(segs, o[i] + ts[:, None] * d[i]) - THRESHOLD
        k = np.nonzero(f > 0)[0]
        if not len(k):
            return np.inf
        lo, hi = ts[k[0] - 1], ts[k[0]]
        for _ in range(80):
            mid = 0.5 * (lo + hi)
            lo, hi = (lo, mid) if segment_field(segs, o[i] + mid * d[i]) > THRESHOLD else (mid, hi)
        return 0.5 * (lo + hi)

    expect = np.array([root(i) for i in range(len(o))])
    assert np.isfinite(expect).sum() > 80
    np.testing.assert_array_equal(np.isfinite(t), np.isfinite(expect))
    hit = np.isfinite(expect)
    np.testing.assert_allclose(t[hit], expect[hit], atol=3e-6)   # Embree's float t: a few ulps
    p = o[hit] + t[hit, None] * d[hit]
    h = 1e-6
    grad = np.stack([(segment_field(segs, p + h * e) - segment_field(segs, p - h * e)) / (2 * h) for e in np.eye(3)],
                    axis=1)
    expect_n = -grad / np.linalg.norm(grad, axis=1, keepdims=True)
    expect_n *= np.where(np.einsum("ij,ij->i", expect_n, d[hit]) > 0, -1, 1)[:, None]
    np.testing.assert_allclose(n[hit] / np.linalg.norm(n[hit], axis=1, keepdims=True), expect_n, atol=1e-5)


def test_gr_blob_takes_segments(write, load):
    p = write("seg.lua", "local b = gr.blob('b', {{0, 0, 0, 1, 1}, {segment = {{0, 0, 0}, {2, 0, 0}}, radius = 0.5,"
                         " strength = 1}}, 0.3)\n"
                         "gr.render(b, 'x.png', 8, 8, {0, 0, 5}, {0, 0, -1}, {0, 1, 0}, 50, {0, 0, 0}, {})\n")
    flat = load(p)[0].flat
    assert list(flat.shape_params) == [2, 0.3, 0, 0, 0, 0, 0, 0, 1, 1, 0, 0, 0, 2, 0, 0, 0.5, 1]


@pytest.mark.parametrize("entry, message", [
    ("{segment = {{0, 0, 0}}, radius = 1, strength = 1}", "ball 1: segment: two points {{x, y, z}, {x, y, z}} expected"),
    ("{segment = {{0, 0, 0}, {1, 0, 0}}, strength = 1}", "ball 1: a segment needs radius = number > 0"),
    ("{segment = {{0, 0, 0}, {1, 0, 0}}, radius = 0, strength = 1}", "ball 1: radius > 0 expected, got 0"),
    ("{segment = {{0, 0, 0}, {1, 0}}, radius = 1, strength = 1}", "ball 1: segment[2]: 3-tuple expected"),
    ("{segmnt = {{0, 0, 0}, {1, 0, 0}}, radius = 1, strength = 1}", "ball 1: unknown field 'segmnt'"),
])
def test_bad_segments_are_one_line(write, load, entry, message):
    p = write("bad.lua", f"local r = gr.node('r')\nlocal b = gr.blob('b', {{{entry}}}, 0.5)\n")
    with pytest.raises(RtError) as e:
        load(p)
    assert e.value.line == 2 and message in e.value.message, str(e.value)


def first_entry(member, o, d, t_far=20.0, steps=20000) -> float:
    """The first t > 0 where member(o + t d) becomes true: sampled, then bisected."""
    t = np.linspace(1e-6, t_far, steps)
    inside = member(o + t[:, None] * d)
    k = np.nonzero(inside)[0]
    if not len(k):
        return np.inf
    lo, hi = t[k[0] - 1], t[k[0]]
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if member(mid * d + o) else (mid, hi)
    return 0.5 * (lo + hi)


def csg_scene(op, second_kind, second_matrix):
    """BALLS (the blob) op a second leaf, through the core's CSG."""
    s = _core.Scene()
    blob = blob_params(BALLS, THRESHOLD)
    params = np.zeros((2, len(blob)))
    params[0] = blob
    s.add_csg(np.array([(_core.CsgOp.leaf, 0, 0), (_core.CsgOp.leaf, 1, 0), (op, 0, 1)], np.int32), 2,
              np.array([BLOB, second_kind], np.int32), np.array([np.eye(4)[:3], np.asarray(second_matrix)[:3]]),
              np.array([0, 1], np.int32), params, [None, None], np.eye(4)[None, :3])
    s.set_materials([material(kd=(1, 1, 1)), material(kd=(1, 0, 0))])
    s.commit()
    return s


@pytest.mark.parametrize("op", ["difference", "intersection", "union"])
def test_a_blob_is_a_csg_operand(op):
    """The blob minus, within or with a sphere of radius 0.7 at (0.3, 0.3, 0.5): the first
    surface along each ray is where numpy's membership test (the field above the threshold,
    the sphere's inside) first holds, and its material is the leaf that made it."""
    centre, radius = np.array([0.3, 0.3, 0.5]), 0.7
    m = np.diag([radius, radius, radius, 1.0])
    m[:3, 3] = centre

    def member(p):
        a = field(BALLS, p) > THRESHOLD
        b = ((p - centre) ** 2).sum(-1) <= radius**2
        return {"difference": a & ~b, "intersection": a & b, "union": a | b}[op]

    o, d = random_rays(300, 3)
    t, n, mat = csg_scene(_core.CsgOp[op], _core.ShapeKind.sphere, m).intersect(o, d)
    expect = np.array([first_entry(member, o[i], d[i]) for i in range(len(o))])
    assert np.isfinite(expect).sum() > 40
    np.testing.assert_array_equal(np.isfinite(t), np.isfinite(expect))
    hit = np.isfinite(expect)
    np.testing.assert_allclose(t[hit], expect[hit], atol=1e-5)
    # the sphere's surface where a point of it bounds the result, else the blob's
    p = o[hit] + t[hit, None] * d[hit]
    on_sphere = np.abs(np.linalg.norm(p - centre, axis=1) - radius) < 1e-5
    assert (mat[hit] == np.where(on_sphere, 1, 0)).all()
    assert on_sphere.any() and (~on_sphere).any()
    # every normal faces back along the ray
    assert (np.einsum("ij,ij->i", n[hit], d[hit]) < 0).all()


def test_a_blob_csg_from_lua_renders(write, load):
    p = write("csg.lua", "local b = gr.blob('b', {{0, 0, 0, 1, 1}}, 0.5)\n"
                         "local u = gr.difference(b, gr.sphere('s'))\n"
                         "gr.render(u, 'x.png', 8, 8, {0, 0, 5}, {0, 0, -1}, {0, 1, 0}, 50, {0, 0, 0}, {})\n")
    jobs = load(p)
    assert jobs
