"""gr.bezier_patch and gr.patches (ext/shapes/bezier.h): bicubic Bezier patches intersected
exactly by Newton's method over subpatches. A flat patch is its square; on a curved patch
every hit is a point of the patch (evaluated here in numpy at the (u, v) the core reports)
on the ray, with the patch's normal; the Utah teapot's patches meet without cracks (rays
aimed at points of the edges two patches share all hit there); the Newell file format and
its errors."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from shading_helpers import material

from raytracer import _core
from raytracer.driver import build_core_scene
from raytracer.errors import RtError
from raytracer.lua.patches import patch_entry, read_newell
from raytracer.scene.nodes import Where

TEAPOT = Path(__file__).resolve().parents[1] / "scenes" / "teapot.bpt"
RENDER = "gr.render(root, 'x.png', 4, 4, {0, 0, 10}, {0, 0, -1}, {0, 1, 0}, 50, {0, 0, 0}, {})\n"


def bernstein(t):
    t = np.asarray(t, float)[..., None]
    return np.concatenate([(1 - t) ** 3, 3 * t * (1 - t) ** 2, 3 * t * t * (1 - t), t**3], axis=-1)


def evaluate(cp, u, v):
    """Points of the patch cp (16, 3; rows P[v][u]) at arrays u, v."""
    g = cp.reshape(4, 4, 3)
    return np.einsum("...j,...i,jik->...k", bernstein(v), bernstein(u), g)


def scene(patches):
    s = _core.Scene()
    entries = np.concatenate([[len(patches)], np.concatenate([patch_entry(np.asarray(p, float)) for p in patches])])
    s.add_shapes(np.array([_core.ShapeKind.bezier], np.int32), np.eye(4)[None, :3], np.zeros(1, np.int32), entries,
                 None, np.zeros(1, np.int64))
    s.set_materials([material(kd=(1, 1, 1))])
    s.commit()
    return s


def test_a_flat_patch_is_its_square():
    x, y = np.meshgrid(np.arange(4.0), np.arange(4.0))
    cp = np.stack([x.ravel(), y.ravel(), np.zeros(16)], axis=1)   # the square [0, 3]^2, uniformly
    rng = np.random.default_rng(1)
    xy = rng.uniform(-0.5, 3.5, size=(300, 2))
    o = np.concatenate([xy, np.full((300, 1), 5.0)], axis=1)
    info = scene([cp]).surface_info(o, np.tile([0.0, 0, -1], (300, 1)))
    inside = (xy >= 0).all(1) & (xy <= 3).all(1)
    np.testing.assert_array_equal(np.isfinite(info["t"]), inside)
    np.testing.assert_allclose(info["t"][inside], 5, atol=1e-9)
    np.testing.assert_allclose(info["uv"][inside], xy[inside] / 3, atol=1e-7)
    np.testing.assert_allclose(np.abs(info["ng"][inside][:, 2]), 1, atol=1e-9)


@pytest.mark.parametrize("size", [3e-3, 3.0, 3e3])
def test_uv_at_any_scale(size):
    """The patch's (u, v) at a hit is found again from the hit point, at a step relative to
    the patch's size: right for a millimetre patch and a kilometre one alike."""
    x, y = np.meshgrid(np.arange(4.0), np.arange(4.0))
    cp = np.stack([x.ravel(), y.ravel(), 0.2 * np.sin(x.ravel())], axis=1) * (size / 3)
    xy = np.array([[0.7, 0.4], [2.2, 1.9], [1.5, 2.8]]) * (size / 3)
    o = np.concatenate([xy, np.full((3, 1), 2.0 * size)], axis=1)
    info = scene([cp]).surface_info(o, np.tile([0.0, 0, -1], (3, 1)))
    np.testing.assert_allclose(info["uv"], xy / size, atol=1e-6)


def test_hits_on_a_curved_patch_are_points_of_the_patch():
    rng = np.random.default_rng(2)
    x, y = np.meshgrid(np.arange(4.0) - 1.5, np.arange(4.0) - 1.5)
    cp = np.stack([x.ravel(), y.ravel(), rng.uniform(-1, 1, 16)], axis=1)
    # x and y control points on a uniform grid: the patch is a height field over the square
    # [-1.5, 1.5]^2 (x = 3u - 1.5, y = 3v - 1.5), so every ray below goes through it
    o = np.concatenate([rng.uniform(-1.2, 1.2, size=(300, 2)), np.full((300, 1), 2.0)], axis=1)
    d = np.concatenate([rng.uniform(-0.05, 0.05, size=(300, 2)), -np.ones((300, 1))], axis=1)
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    info = scene([cp]).surface_info(o, d)
    hit = np.isfinite(info["t"])
    assert hit.all()
    u, v = info["uv"][hit, 0], info["uv"][hit, 1]
    p = evaluate(cp, u, v)
    np.testing.assert_allclose(p, o[hit] + info["t"][hit, None] * d[hit], atol=2e-6)
    # the normal is Pu x Pv (up to side), from numpy's derivatives
    h = 1e-6
    pu = (evaluate(cp, u + h, v) - evaluate(cp, u - h, v)) / (2 * h)
    pv = (evaluate(cp, u, v + h) - evaluate(cp, u, v - h)) / (2 * h)
    n = np.cross(pu, pv)
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    np.testing.assert_allclose(np.abs(np.einsum("ij,ij->i", n, info["ng"][hit])), 1, atol=1e-6)


def shared_edges(cps):
    """(patch, edge) pairs whose edge curve another patch also has (the same 4 control
    points, either way round), leaving out edges collapsed to a point. Edges: v = 0, v = 1,
    u = 0, u = 1."""
    owners = {}
    for k, cp in enumerate(cps):
        g = cp.reshape(4, 4, 3)
        for e, pts in enumerate([g[0], g[3], g[:, 0], g[:, 3]]):
            if np.ptp(pts, axis=0).max() > 1e-9:
                key = min(tuple(np.round(pts, 6).ravel()), tuple(np.round(pts[::-1], 6).ravel()))
                owners.setdefault(key, []).append((k, e))
    return sorted(pair for found in owners.values() if len(found) > 1 for pair in found)


def test_the_teapots_patches_meet_without_cracks():
    """Rays straight at points of every edge two patches share, from just off the surface:
    each hits there (a crack would let some through)."""
    patches, vertices = read_newell(TEAPOT, Where("t.lua", 1))
    v = np.array(vertices)
    cps = [v[np.array(p) - 1] for p in patches]
    s = scene(cps)
    pairs = shared_edges(cps)
    assert len(pairs) > 60
    aimed, hits = 0, 0
    t = np.linspace(0.03, 0.97, 11)
    for k, e in pairs:
        cp = cps[k]
        u, w = [(t, 0 * t), (t, 0 * t + 1), (0 * t, t), (0 * t + 1, t)][e]
        p = evaluate(cp, u, w)
        h = 1e-5
        uu, ww = np.clip(u, h, 1 - h), np.clip(w, h, 1 - h)
        n = np.cross(evaluate(cp, uu + h, ww) - evaluate(cp, uu - h, ww), evaluate(cp, uu, ww + h) - evaluate(cp, uu, ww - h))
        ok = np.linalg.norm(n, axis=1) > 1e-12
        n = n[ok] / np.linalg.norm(n[ok], axis=1, keepdims=True)
        got = s.intersect(p[ok] + 0.01 * n, -n)[0]
        aimed += len(got)
        hits += int((np.abs(got - 0.01) < 1e-5).sum())
    assert aimed > 600
    assert hits == aimed


def test_gr_patches_reads_the_teapot_and_tables(write, load):
    path = write("t.lua", f"root = gr.patches('teapot', '{TEAPOT}')\n" + RENDER)
    flat = load(path)[0].flat
    assert int(flat.shape_params[0]) == 32
    path = write("u.lua", "local v = {}\nfor j = 0, 3 do for i = 0, 3 do v[#v + 1] = {i, j, 0} end end\n"
                 "local idx = {}\nfor k = 1, 16 do idx[k] = k end\n"
                 "root = gr.patches('p', {patches = {idx}, vertices = v})\n" + RENDER)
    assert int(load(path)[0].flat.shape_params[0]) == 1


@pytest.mark.parametrize("text, line, message", [
    ("1\n1,2,3\n1\n0,0,0\n", 2, "16 numbers expected, got 3"),
    ("1\n" + ",".join(["1"] * 16) + "\n2\n0,0,0\n", 3, "2 vertices announced, 1 given"),
    ("1\n" + ",".join(["1"] * 16) + "\n1\n0,x,0\n", 4, "a number expected, got 'x'"),
])
def test_bad_patch_files_name_their_line(write, load, text, line, message):
    write("bad.bpt", text)
    path = write("s.lua", "root = gr.patches('p', 'bad.bpt')\n" + RENDER)
    with pytest.raises(RtError) as e:
        load(path)
    assert e.value.line == line and str(e.value.path).endswith("bad.bpt") and message in e.value.message, str(e.value)


@pytest.mark.parametrize("call, message", [
    ("gr.bezier_patch('p', {{0, 0, 0}})", "gr.bezier_patch: argument 2 (points: 16 {x, y, z} in row order): a list of 16"),
    ("gr.patches('p', {patches = {{1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 17}}, vertices = "
     "{{0, 0, 0}, {0, 0, 0}, {0, 0, 0}, {0, 0, 0}, {0, 0, 0}, {0, 0, 0}, {0, 0, 0}, {0, 0, 0}, {0, 0, 0}, "
     "{0, 0, 0}, {0, 0, 0}, {0, 0, 0}, {0, 0, 0}, {0, 0, 0}, {0, 0, 0}, {0, 0, 0}}})",
     "patch 1: vertex index 17 out of range (1 to 16, 1-based)"),
    ("gr.patches('p', 'nothere.bpt')", "cannot find patch file 'nothere.bpt'"),
])
def test_bad_calls_are_one_line(write, load, call, message):
    path = write("bad.lua", f"local p = {call}\n")
    with pytest.raises(RtError) as e:
        load(path)
    assert e.value.line == 1 and message in e.value.message, str(e.value)


def test_build_core_scene_of_a_patch(write, load):
    path = write("b.lua", "local pts = {}\nfor j = 0, 3 do for i = 0, 3 do pts[#pts + 1] = {i - 1.5, j - 1.5, 0} end end\n"
                 "root = gr.bezier_patch('p', pts)\n" + RENDER)
    s = build_core_scene(load(path)[0])
    s.commit()
    t, _, _ = s.intersect(np.array([[0.3, 0.2, 4.0]]), np.array([[0.0, 0, -1]]))
    assert abs(t[0] - 4) < 1e-9
