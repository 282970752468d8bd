"""gr.implicit and gr.implicit_points (ext/shapes/implicit.h): a sampled field's surface f = 0,
trilinear between samples, solid where f < 0 inside the grid's box. Hits against the first
root of the same trilinear field found here in numpy (dense sampling and bisection), exact
on fields trilinear interpolation reproduces (a plane), close to the closed form of a
sampled sphere; the box's faces close the solid; a CSG operand; interpolating surfaces pass
through their points; one-line errors."""
from __future__ import annotations

import numpy as np
import pytest
from shading_helpers import material

from raytracer import _core
from raytracer.driver import build_core_scene
from raytracer.errors import RtError

IMPLICIT = _core.ShapeKind.implicit
RENDER = "gr.render(root, 'x.png', 4, 4, {0, 0, 10}, {0, 0, -1}, {0, 1, 0}, 50, {0, 0, 0}, {})\n"


def grid_params(f, n, lo=(-1, -1, -1), hi=(1, 1, 1)):
    axes = [np.linspace(lo[i], hi[i], n) for i in range(3)]
    z, y, x = np.meshgrid(axes[2], axes[1], axes[0], indexing="ij")
    return np.concatenate([[n, n, n, *lo, *hi], f(x, y, z).ravel()])


def scene(params):
    s = _core.Scene()
    s.add_shapes(np.array([IMPLICIT], np.int32), np.eye(4)[None, :3], np.zeros(1, np.int32), params, None,
                 np.zeros(1, np.int64))
    s.set_materials([material(kd=(1, 1, 1))])
    s.commit()
    return s


def trilinear(params, p):
    """The field numpy-side, at points p (N, 3) inside the box."""
    n = int(params[0])
    lo, hi = params[3:6], params[6:9]
    v = params[9:].reshape(n, n, n)   # [z, y, x]
    g = (p - lo) / (hi - lo) * (n - 1)
    c = np.clip(np.floor(g).astype(int), 0, n - 2)
    f = g - c
    out = np.zeros(len(p))
    for dz in (0, 1):
        for dy in (0, 1):
            for dx in (0, 1):
                w = (f[:, 0] if dx else 1 - f[:, 0]) * (f[:, 1] if dy else 1 - f[:, 1]) * (f[:, 2] if dz else 1 - f[:, 2])
                out += w * v[c[:, 2] + dz, c[:, 1] + dy, c[:, 0] + dx]
    return out


def first_root(params, o, d, steps=40000):
    lo, hi = params[3:6], params[6:9]
    with np.errstate(divide="ignore", invalid="ignore"):
        t0 = np.nanmax(np.minimum((lo - o) / d, (hi - o) / d))
        t1 = np.nanmin(np.maximum((lo - o) / d, (hi - o) / d))
    if not t0 < t1:
        return np.inf
    t = np.linspace(t0 + 1e-9, t1 - 1e-9, steps)
    inside = trilinear(params, o + t[:, None] * d) < 0
    k = np.nonzero(inside)[0]
    if not len(k):
        return np.inf
    if k[0] == 0:
        return t0   # the box's face
    a, b = t[k[0] - 1], t[k[0]]
    for _ in range(60):
        m = 0.5 * (a + b)
        a, b = (a, m) if trilinear(params, (o + m * d)[None])[0] < 0 else (m, b)
    return 0.5 * (a + b)


def rays(n, seed):
    rng = np.random.default_rng(seed)
    o = rng.normal(size=(n, 3))
    o = 5 * o / np.linalg.norm(o, axis=1, keepdims=True)
    d = rng.uniform(-0.9, 0.9, size=(n, 3)) - o
    return o, d / np.linalg.norm(d, axis=1, keepdims=True)


def test_hits_are_the_first_root_of_the_trilinear_field():
    # a lumpy field: a sphere with ripples, on a coarse grid so the cells matter
    params = grid_params(lambda x, y, z: x * x + y * y + z * z - 0.6 + 0.15 * np.sin(5 * x) * np.cos(4 * y), 12)
    o, d = rays(200, 1)
    t, n, _ = scene(params).intersect(o, d)
    expect = np.array([first_root(params, o[i], d[i]) for i in range(len(o))])
    assert np.isfinite(expect).sum() > 60
    np.testing.assert_array_equal(np.isfinite(t), np.isfinite(expect))
    hit = np.isfinite(t)
    np.testing.assert_allclose(t[hit], expect[hit], atol=3e-6)
    assert (np.einsum("ij,ij->i", n[hit], d[hit]) < 0).all()


def test_a_plane_is_exact_and_its_normal_straight():
    params = grid_params(lambda x, y, z: y - 0.3 + 0 * x, 5)
    o = np.array([[0.2, 4.0, -0.3], [-0.7, 4.0, 0.9]])
    t, n, _ = scene(params).intersect(o, np.tile([0.0, -1, 0], (2, 1)))
    np.testing.assert_allclose(t, 3.7, atol=1e-6)
    np.testing.assert_allclose(n / np.linalg.norm(n, axis=1, keepdims=True), [[0, 1, 0]] * 2, atol=1e-9)


def test_a_sampled_sphere_is_close_to_the_sphere():
    r = 0.7
    params = grid_params(lambda x, y, z: np.sqrt(x * x + y * y + z * z) - r, 65)
    y = np.linspace(-0.6, 0.6, 13)
    o = np.stack([np.zeros_like(y), y, np.full_like(y, 5.0)], axis=1)
    t, _, _ = scene(params).intersect(o, np.tile([0.0, 0, -1], (len(y), 1)))
    np.testing.assert_allclose(t, 5 - np.sqrt(r * r - y * y), atol=2e-3)


def test_the_box_closes_the_solid():
    # f < 0 everywhere: the solid is the grid's box, with the faces' normals
    params = grid_params(lambda x, y, z: -1 + 0 * x, 3, lo=(-1, -0.5, -1), hi=(1, 0.5, 1))
    o = np.array([[0.0, 3, 0], [3.0, 0.1, 0.2], [0.0, 0, -3]])
    d = np.array([[0.0, -1, 0], [-1.0, 0, 0], [0.0, 0, 1]])
    t, n, _ = scene(params).intersect(o, d)
    np.testing.assert_allclose(t, [2.5, 2, 2], atol=1e-6)
    np.testing.assert_allclose(n, [[0, 1, 0], [1, 0, 0], [0, 0, -1]], atol=1e-12)


def test_gr_implicit_from_lua_is_a_csg_operand(write, load):
    path = write("i.lua", """
        local ball = gr.implicit('ball', function(x, y, z) return x * x + y * y + z * z - 0.64 end,
                                 {bounds = {{-1, -1, -1}, {1, 1, 1}}, resolution = 32})
        local cut = gr.cube('cut')
        cut:translate(0, -0.5, -0.5)
        root = gr.difference('d', ball, cut)   -- the half at x < 0 stays
    """ + RENDER)
    s = build_core_scene(load(path)[0])
    s.commit()
    o = np.array([[-0.3, 0, 5], [0.3, 0, 5], [3, 0, 0]])
    d = np.array([[0.0, 0, -1], [0.0, 0, -1], [-1.0, 0, 0]])
    t, _, _ = s.intersect(o, d)
    assert abs(t[0] - (5 - np.sqrt(0.64 - 0.09))) < 2e-3
    assert abs(t[1] - (5 - np.sqrt(0.64 - 0.09))) < 2e-3   # in front of the cut (z > 0.5): the ball
    assert abs(t[2] - 3) < 1e-6   # along -x: the cut's face x = 0


def test_interpolating_surface_passes_through_its_points(write, load, capsys):
    # points on an ellipsoid with its normals: the fitted surface goes through them
    rng = np.random.default_rng(3)
    u = rng.normal(size=(40, 3))
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    axes = np.array([1.0, 0.6, 0.8])
    pts = u * axes
    nrm = u / axes

    def table(a):
        return "{" + ", ".join("{" + ", ".join(repr(float(x)) for x in r) + "}" for r in a) + "}"

    path = write("p.lua", f"root = gr.implicit_points('fit', {table(pts)}, {table(nrm)}, {{resolution = 48}})\n"
                 + RENDER)
    s = build_core_scene(load(path)[0])
    s.commit()
    nn = nrm / np.linalg.norm(nrm, axis=1, keepdims=True)
    t, _, _ = s.intersect(pts + 3 * nn, -nn)
    np.testing.assert_allclose(t, 3, atol=0.01)


@pytest.mark.parametrize("call, line, message", [
    ("gr.implicit('s', 3)", 1, "gr.implicit: argument 2 (f): a function f(x, y, z) expected, got the number 3"),
    ("gr.implicit('s', function() return 1 end, {resolution = 1000})", 1,
     "options.resolution: a whole number of cells from 2 to 256 expected, got the number 1000"),
    ("gr.implicit('s', function() return 1 end, {bounds = {{0, 0, 0}, {1, -1, 1}}})", 1,
     "options.bounds: each coordinate of the first corner below the second's expected"),
    ("gr.implicit('s', function() return 1 end, {bound = 1})", 1, "unknown field 'bound'"),
    ("gr.implicit('s', function(x) if x > 0 then return 'a' end return 1 end, {resolution = 2})", 1,
     "gr.implicit: f(1, -1, -1) returned the string 'a'; a number expected"),
    ("gr.implicit('s', function(x)\n  error('inside f')\nend)", 2, "inside f"),
    ("gr.implicit_points('s', {{0, 0, 0}}, {{0, 0, 0}})", 1, "argument 3 (normals)[1]: a non-zero vector expected"),
    ("gr.implicit_points('s', {{0, 0, 0}, {1, 0, 0}}, {{0, 1, 0}})", 1,
     "argument 3 (normals): one normal a point expected (2), got 1"),
])
def test_errors_are_one_line(write, load, call, line, message):
    path = write("bad.lua", f"local s = {call}\n")
    with pytest.raises(RtError) as e:
        load(path)
    assert e.value.line == line and message in e.value.message, str(e.value)
