"""CSG truth tables: along random rays, the spans rt reports (every surface, found by
tracing on from each hit) must agree with point-membership tests done here in numpy on the
operands' own definitions, for union, intersection, difference, nested trees, transformed
operands and a mesh operand; plus the normals' sides, the leaves' materials, coincident
faces, and the gr-level errors."""
from __future__ import annotations

import zlib

import numpy as np
import pytest
from matrices import R, S, T
from shading_helpers import quadric_params, shape_params

from raytracer import _core
from raytracer.errors import RtError

SPHERE, BOX, CYLINDER, CONE, TORUS, PLANE, QUADRIC = (_core.ShapeKind[k] for k in (
    "sphere", "box", "cylinder", "cone", "torus", "plane", "quadric"))
# x^2 - y^2 / 2 + z^2 <= 0.15 inside [-1, 1]^3 (a waisted column, closed by the box)
HYPERBOLOID = quadric_params((1, -0.5, 1, 0, 0, 0, 0, 0, 0, -0.15))
LEAF, UNION, INTERSECTION, DIFFERENCE = _core.CsgOp.leaf, _core.CsgOp.union, _core.CsgOp.intersection, \
    _core.CsgOp.difference


def inside(kind, p, r=0.3):
    x, y, z = p[..., 0], p[..., 1], p[..., 2]
    if kind == SPHERE:
        return x * x + y * y + z * z <= 1
    if kind == BOX:
        return (p >= 0).all(-1) & (p <= 1).all(-1)
    if kind == CYLINDER:
        return (x * x + z * z <= 1) & (np.abs(y) <= 1)
    if kind == CONE:
        return (x * x + z * z <= ((1 - y) / 2) ** 2) & (np.abs(y) <= 1)
    if kind == TORUS:
        return (np.sqrt(x * x + z * z) - 1) ** 2 + y * y <= r * r
    if kind == PLANE:
        return y <= 0
    if kind == QUADRIC:
        return (x * x - y * y / 2 + z * z - 0.15 <= 0) & (np.abs(p) <= 1).all(-1)
    raise ValueError(kind)


CUBE_OBJ = "\n".join(["v -.5 -.5 -.5", "v .5 -.5 -.5", "v .5 .5 -.5", "v -.5 .5 -.5",
                      "v -.5 -.5 .5", "v .5 -.5 .5", "v .5 .5 .5", "v -.5 .5 .5",
                      "f 1 4 3 2", "f 5 6 7 8", "f 1 2 6 5", "f 3 4 8 7", "f 2 3 7 6", "f 1 5 8 4"])
MESH = _core.ShapeKind.mesh


class Tree:
    """A CSG expression over leaves (kind, matrix, material) for both rt and numpy."""

    def __init__(self):
        self.leaves, self.nodes = [], []

    def leaf(self, kind, matrix, material=0):
        self.leaves.append((kind, np.asarray(matrix, float), material))
        self.nodes.append((LEAF, len(self.leaves) - 1, 0))
        return len(self.nodes) - 1

    def op(self, op, a, b):
        self.nodes.append((op, a, b))
        return len(self.nodes) - 1

    def member(self, node, p):
        op, a, b = self.nodes[node]
        if op == LEAF:
            kind, m, _ = self.leaves[a]
            q = (p - m[:3, 3]) @ np.linalg.inv(m[:3, :3]).T
            return inside(BOX, q + 0.5) if kind == MESH else inside(kind, q)
        x, y = self.member(a, p), self.member(b, p)
        return {UNION: x | y, INTERSECTION: x & y, DIFFERENCE: x & ~y}[op]

    def scene(self, root, world=np.eye(4)):
        s = _core.Scene()
        mesh = _core.Mesh.parse(CUBE_OBJ, "cube.obj")
        kinds = np.array([k for k, _, _ in self.leaves], np.int32)
        params = np.zeros((len(self.leaves), len(HYPERBOLOID)))
        params[kinds == TORUS, :1] = shape_params("torus", tube_radius=0.3)
        params[kinds == QUADRIC] = HYPERBOLOID
        s.add_csg(np.array(self.nodes, np.int32), root, kinds, np.array([m[:3] for _, m, _ in self.leaves]),
                  np.array([mat for _, _, mat in self.leaves], np.int32), params,
                  [mesh if k == MESH else None for k, _, _ in self.leaves], np.asarray(world, float)[None, :3])
        s.set_materials([_core.Material()] * 4)
        s.commit()
        return s


def all_crossings(scene, o, d, limit=12, step=1e-4):
    """Every surface along each ray: trace, restart a little past the hit, trace again
    (rays reach Embree in float, so the restart must clear the rounding of the origin)."""
    n = len(o)
    ts = np.full((n, limit), np.inf)
    front = np.zeros((n, limit), bool)
    mats = np.full((n, limit), -1)
    start = np.zeros(n)
    active = np.ones(n, bool)
    for k in range(limit):
        idx = np.nonzero(active)[0]
        if not len(idx):
            break
        info = scene.surface_info(o[idx] + d[idx] * start[idx, None], d[idx])
        t = start[idx] + info["t"]
        ts[idx, k], front[idx, k], mats[idx, k] = t, info["front"], info["material"]
        hit = np.isfinite(t)
        start[idx[hit]] = t[hit] + step
        active[idx[~hit]] = False
    return ts, front, mats


def close_slivers(ts, front, step=1e-4):
    """Where all_crossings' restart step jumped a crossing (a sliver or gap thinner than
    the step: rt reports an entry then another entry or nothing, or an exit then another
    exit), put the skipped one back just after the previous crossing. Returns the new
    arrays and how many were put back."""
    ts, front = ts.copy(), front.copy()
    fixed = 0
    for i in range(len(ts)):
        row_t, row_f = list(ts[i][np.isfinite(ts[i])]), list(front[i][np.isfinite(ts[i])])
        k = 0
        while k < len(row_t):
            expect_entry = k % 2 == 0
            if row_f[k] != expect_entry and k > 0:
                row_t.insert(k, row_t[k - 1] + step / 2)
                row_f.insert(k, expect_entry)
                fixed += 1
            k += 1
        if len(row_t) % 2:
            row_t.append(row_t[-1] + step / 2)
            row_f.append(False)
            fixed += 1
        m = min(len(row_t), ts.shape[1])
        ts[i, :], front[i, :] = np.inf, False
        ts[i, :m], front[i, :m] = row_t[:m], row_f[:m]
    return ts, front, fixed


def check_against_membership(tree, root, world=np.eye(4), n=400, seed=0):
    rng = np.random.default_rng(seed)
    o = rng.normal(size=(n, 3))
    o = o / np.linalg.norm(o, axis=1, keepdims=True) * 5 + world[:3, 3]
    target = world[:3, 3] + rng.uniform(-1.3, 1.3, (n, 3))
    d = target - o
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    ts, front, _ = all_crossings(tree.scene(root, world), o, d)
    ts, front, slivers = close_slivers(ts, front)
    assert slivers <= 0.01 * n
    samples = np.linspace(0.01, 10, 1500)
    winv = np.linalg.inv(world)
    pts = o[:, None] + d[:, None] * samples[None, :, None]
    local = pts @ winv[:3, :3].T + winv[:3, 3]
    truth = tree.member(root, local)
    # rt's view: inside after an odd number of crossings (the rays start outside)
    count = (ts[:, None, :] < samples[None, :, None]).sum(-1)
    reported = count % 2 == 1
    near = (np.abs(ts[:, None, :] - samples[None, :, None]) < 5e-3).any(-1)
    bad = (truth != reported) & ~near
    assert not bad.any(), f"{bad.any(1).sum()} of {n} rays disagree with point membership"
    # the sides: every odd crossing enters (front), every even one leaves
    finite = np.isfinite(ts)
    k = np.broadcast_to(np.arange(ts.shape[1]), ts.shape)
    np.testing.assert_array_equal(front[finite], (k % 2 == 0)[finite])
    assert truth.any() and (~truth).any()
    return ts


def two(kind_a, ma, kind_b, mb, op):
    t = Tree()
    a = t.leaf(kind_a, ma, 1)
    b = t.leaf(kind_b, mb, 2)
    return t, t.op(op, a, b)


PAIRS = {
    "sphere-box": (SPHERE, np.eye(4), BOX, T(-0.2, -0.2, -0.2)),
    "cylinder-sphere": (CYLINDER, R("z", 30) @ S(0.6, 1.2, 0.6), SPHERE, T(0.4, 0.5, 0) @ S(0.8, 0.8, 0.8)),
    "torus-cone": (TORUS, R("x", 20), CONE, T(0.5, 0, 0) @ S(0.8, 1, 0.8)),
    "quadric-cylinder": (QUADRIC, R("x", 30), CYLINDER, T(0.5, 0, 0) @ S(0.5, 1.2, 0.5)),
    "box-mesh": (BOX, T(-0.5, -0.5, -0.5), MESH, R("y", 45) @ T(0.3, 0.4, 0) @ S(1.2, 1, 1.2)),
}


@pytest.mark.slow
@pytest.mark.parametrize("op", [UNION, INTERSECTION, DIFFERENCE], ids=["union", "intersection", "difference"])
@pytest.mark.parametrize("pair", PAIRS)
def test_truth_tables_on_random_rays(pair, op):
    ka, ma, kb, mb = PAIRS[pair]
    tree, root = two(ka, ma, kb, mb, op)
    check_against_membership(tree, root, seed=zlib.crc32(pair.encode()) % 1000 + op)


def test_nested_transformed_trees_and_a_half_space():
    """((sphere U cylinder) - mesh cube) n (below a tilted plane), the whole solid moved."""
    t = Tree()
    s = t.leaf(SPHERE, S(1.1, 0.9, 1.1), 0)
    c = t.leaf(CYLINDER, R("x", 90) @ S(0.4, 1.6, 0.4), 1)
    m = t.leaf(MESH, T(0.5, 0.5, 0.5) @ S(0.9, 0.9, 0.9), 2)
    p = t.leaf(PLANE, R("z", 20) @ T(0, 0.3, 0), 3)
    root = t.op(INTERSECTION, t.op(DIFFERENCE, t.op(UNION, s, c), m), p)
    check_against_membership(t, root, world=T(1, 2, -1) @ R("y", 30) @ S(1.3, 1.3, 1.3), n=300, seed=4)


def test_subtracted_surfaces_face_out_of_the_result_and_keep_their_material():
    """Box [0,1]^3 minus a sphere of radius 0.5 at (1, 0.5, 0.5) (material 2): along x at
    the centre line the ray enters the box at x = 0, then leaves the result where it enters
    the sphere, at x = 0.5, on the sphere's surface: material 2, normal (+1, 0, 0) there (out
    of the result, into the hole), not the sphere's own outward (-1, 0, 0)."""
    tree, root = two(BOX, np.eye(4), SPHERE, T(1, 0.5, 0.5) @ S(0.5, 0.5, 0.5), DIFFERENCE)
    sc = tree.scene(root)
    o, d = np.array([[-1, 0.5, 0.5]]), np.array([[1.0, 0, 0]])
    ts, front, mats = all_crossings(sc, o, d)
    np.testing.assert_allclose(ts[0, :2], [1, 1.5], atol=1e-6)
    assert list(mats[0, :2]) == [1, 2] and list(front[0, :2]) == [True, False]
    info = sc.surface_info(o + d * 1.2, d)
    np.testing.assert_allclose(info["ng"][0], [-1, 0, 0], atol=1e-6)   # facing the ray, as always
    assert not info["front"][0]           # arriving from inside the result: outward normal is +x


def test_coincident_faces_make_no_surface():
    """A - B with B's front face on A's front face (both at x = 0), and A U B of two unit
    cubes touching at x = 1: neither shows the shared face."""
    tree, root = two(BOX, np.eye(4), BOX, T(0, 0.25, 0.25) @ S(0.5, 0.5, 0.5), DIFFERENCE)
    ts, _, _ = all_crossings(tree.scene(root), np.array([[-1, 0.5, 0.5]]), np.array([[1.0, 0, 0]]))
    np.testing.assert_allclose(ts[0, :2], [1.5, 2], atol=1e-6)     # the first surface is the hole's end
    tree, root = two(BOX, np.eye(4), BOX, T(1, 0, 0), UNION)
    ts, _, mats = all_crossings(tree.scene(root), np.array([[-1, 0.5, 0.5]]), np.array([[1.0, 0, 0]]))
    np.testing.assert_allclose(ts[0, :2], [1, 3], atol=1e-6)
    assert np.isinf(ts[0, 2])


# -- through the gr API -----------------------------------------------------------------------
ERRORS = [
    ("gr.union(gr.disc('d'), gr.sphere('s'))", ["gr.union", "disc 'd'", "bounds no volume"]),
    ("gr.difference('x', gr.sphere('s'))", ["gr.difference", "operand 2", "node expected, got nil"]),
    ("gr.intersection(gr.sphere('a'), gr.sphere('b'), gr.sphere('c'))", ["two operands expected"]),
    ("gr.union(gr.sphere('a'), gr.sphere('b')):add_child(gr.sphere('c'))", ["takes no children"]),
    ("gr.union(gr.sphere('a'), 5)", ["operand 2", "the number 5"]),
]


@pytest.mark.parametrize("line,fragments", ERRORS, ids=[e[1][0] + str(i) for i, e in enumerate(ERRORS)])
def test_csg_argument_errors_name_the_line(tmp_path, line, fragments):
    from raytracer.api import load
    p = tmp_path / "bad.lua"
    p.write_text("local x = 1\n" + line + "\n")
    with pytest.raises(RtError) as e:
        load(str(p))
    msg = str(e.value)
    assert msg.startswith(f"{p}:2: ") or ":2: " in msg, msg
    for f in fragments:
        assert f in msg, msg


def test_a_flat_shape_nested_in_an_operand_is_reported_at_render(tmp_path):
    from raytracer.api import load
    p = tmp_path / "bad.lua"
    p.write_text("local g = gr.node('g')\ng:add_child(gr.rectangle('r'))\n"
                 "local u = gr.union('u', g, gr.sphere('s'))\n"
                 "gr.render(u, 'x.png', 4, 4, {0,0,5}, {0,0,-1}, {0,1,0}, 50, {0,0,0}, {})\n")
    with pytest.raises(RtError) as e:
        load(str(p))
    assert ":3: " in str(e.value) and "rectangle 'r'" in str(e.value)


def test_materials_instancing_and_transforms_through_the_dag(tmp_path):
    """One CSG node under two parents is one tree with two placements; a leaf without a
    material takes the CSG node's, a leaf with one keeps it; operand transforms are in the
    tree, the CSG node's own in each placement."""
    from raytracer.api import load
    p = tmp_path / "s.lua"
    p.write_text("""
local red = gr.material({1, 0, 0}, {0, 0, 0}, 1)
local blue = gr.material({0, 0, 1}, {0, 0, 0}, 1)
local a = gr.sphere('a')
local b = gr.cube('b'); b:set_material(blue); b:translate(0.5, 0, 0)
local u = gr.union('u', a, b); u:set_material(red); u:scale(2, 2, 2)
local root = gr.node('root')
local p1 = gr.node('p1'); p1:translate(10, 0, 0); p1:add_child(u); root:add_child(p1)
local p2 = gr.node('p2'); p2:translate(-10, 0, 0); p2:add_child(u); root:add_child(p2)
gr.render(root, 'x.png', 4, 4, {0, 0, 30}, {0, 0, -1}, {0, 1, 0}, 50, {0, 0, 0}, {})
""")
    flat = load(str(p))[0].flat
    assert len(flat.csg_groups) == 1
    g = flat.csg_groups[0]
    assert len(g.matrices) == 2
    np.testing.assert_allclose(sorted(g.matrices[:, 0, 3]), [-10, 10])
    np.testing.assert_allclose(g.matrices[0, :3, :3], 2 * np.eye(3))
    colours = [flat.materials[i].kd for i in g.leaf_materials]
    assert colours == [(1, 0, 0), (0, 0, 1)]
    np.testing.assert_allclose(g.leaf_matrices[1][:, 3], [0.5, 0, 0])
    assert list(g.nodes[g.root]) == [UNION, 0, 1]


def test_csg_scene_is_the_same_at_any_thread_count(tmp_path):
    from pathlib import Path

    from raytracer.api import load
    from raytracer.driver import RenderSettings, render_job
    scene = Path(__file__).resolve().parent.parent / "scenes" / "csg.lua"
    job = load(str(scene))[0]
    one = render_job(job, RenderSettings(width=96, height=72, threads=1)).image
    two = render_job(job, RenderSettings(width=96, height=72, threads=2)).image
    np.testing.assert_array_equal(one, two)


@pytest.mark.parametrize("body,fragments", [
    ("local e = gr.node('empty')\nlocal u = gr.union('u', e, gr.sphere('s'))\n",
     [":2: ", "gr.union 'u'", "operand 1 ('empty') of 'u' holds no geometry"]),
    ("local n = gr.node('n')\nlocal u = gr.union('u', gr.sphere('s'), n)\nn:add_child(u)\n",
     [":2: ", "the CSG operands make a cycle (u -> n -> u)"]),
])
def test_csg_errors_found_at_render_name_the_csg_call(tmp_path, body, fragments):
    from raytracer.api import load
    p = tmp_path / "bad.lua"
    p.write_text(body + "gr.render(u, 'x.png', 4, 4, {0,0,5}, {0,0,-1}, {0,1,0}, 50, {0,0,0}, {})\n")
    with pytest.raises(RtError) as e:
        load(str(p))
    for f in fragments:
        assert f in str(e.value), str(e.value)


def test_a_csg_error_through_the_cli_is_one_line_and_exit_2(tmp_path):
    import subprocess
    import sys
    p = tmp_path / "bad.lua"
    p.write_text("local s = gr.sphere('s')\nlocal u = gr.union(s, gr.disc('flat'))\n")
    proc = subprocess.run([sys.executable, "-m", "raytracer", str(p)], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in proc.stderr
    assert lines[0].startswith(f"{p}:2: gr.union: argument 2 (operand 2): a solid expected, got the disc 'flat'")


@pytest.mark.slow
def test_many_leaves_each_solved_only_near_the_ray():
    """A union of 40 small spheres (as a plain node's subtree becomes) minus a slab: the
    leaves a ray does not pass near are skipped, and the answer must not change."""
    rng = np.random.default_rng(12)
    t = Tree()
    parts = [t.leaf(SPHERE, T(*rng.uniform(-1, 1, 3)) @ S(0.3, 0.3, 0.3), 1) for _ in range(40)]
    while len(parts) > 1:
        parts = [t.op(UNION, parts[i], parts[i + 1]) if i + 1 < len(parts) else parts[i]
                 for i in range(0, len(parts), 2)]
    slab = t.leaf(BOX, T(-2, -0.15, -2) @ S(4, 0.3, 4), 2)
    check_against_membership(t, t.op(DIFFERENCE, parts[0], slab), n=300, seed=8)
