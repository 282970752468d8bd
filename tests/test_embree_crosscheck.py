"""Mesh hit distances against an independent Embree binding (embreex, Embree 4): the
same triangles and rays through both must give the same hits and misses and the same
distances. For cow.obj the triangles fed to embreex come from a separate reading of the
file here, so rt's OBJ parser is checked too."""
from __future__ import annotations

import numpy as np
import pytest

embreex = pytest.importorskip("embreex", reason="embreex (pip install embreex) is the independent reference")
from embreex import rtcore_scene as rtcs  # noqa: E402
from embreex.mesh_construction import TriangleMesh  # noqa: E402

N_RAYS = 4000
MAX_MISMATCH = 4      # rays whose hit/miss may differ: ones through an edge or vertex


def reference(vertices, triangles, o, d):
    """(t, unit geometric normal) from embreex; t = inf on a miss."""
    scene = rtcs.EmbreeScene()
    TriangleMesh(scene, np.ascontiguousarray(vertices, dtype=np.float32),
                 np.ascontiguousarray(triangles, dtype=np.int32))
    res = scene.run(o.astype(np.float32), d.astype(np.float32), output=1)
    t = res["tfar"].astype(np.float64)
    hit = res["geomID"] != -1
    t[~hit] = np.inf
    ng = res["Ng"].astype(np.float64)
    ng[hit] /= np.linalg.norm(ng[hit], axis=1, keepdims=True)
    return t, ng


def rays_around(lo, hi, n, rng):
    """Rays from a sphere around the box [lo, hi], aimed at random points inside it."""
    c, r = (lo + hi) / 2, np.linalg.norm(hi - lo)
    dirs = rng.normal(size=(n, 3))
    o = c + r * dirs / np.linalg.norm(dirs, axis=1, keepdims=True)
    target = lo + (hi - lo) * rng.uniform(size=(n, 3))
    d = target - o
    return o, d / np.linalg.norm(d, axis=1, keepdims=True)


def compare(t, n, t_ref, n_ref, rtol):
    hit, hit_ref = np.isfinite(t), np.isfinite(t_ref)
    assert hit_ref.mean() > 0.2, "the rays must mostly hit for this to mean anything"
    mismatch = int((hit != hit_ref).sum())
    assert mismatch <= MAX_MISMATCH, f"{mismatch} rays hit in one and miss in the other"
    both = hit & hit_ref
    # Where both hit, the distance agrees; a few rays through an edge may pick a different
    # but equally near triangle, which changes nothing here.
    np.testing.assert_allclose(t[both], t_ref[both], rtol=rtol, atol=rtol)
    # same plane: the unit normals agree up to sign (rt's faces the ray)
    cos = np.abs(np.einsum("ij,ij->i", n[both], n_ref[both]))
    assert (cos > 1 - 1e-4).mean() > 0.999


def obj_text(v, f):
    return "".join(f"v {a:.9g} {b:.9g} {c:.9g}\n" for a, b, c in v) + "".join(
        f"f {i + 1} {j + 1} {k + 1}\n" for i, j, k in f)


def blobby_mesh(rng, n_theta=40, n_phi=80):
    """A closed, bumpy UV sphere (not convex, so rays meet it several times)."""
    th = np.linspace(0, np.pi, n_theta)[1:-1]
    ph = np.linspace(0, 2 * np.pi, n_phi, endpoint=False)
    TH, PH = np.meshgrid(th, ph, indexing="ij")
    r = 1 + 0.25 * np.sin(3 * TH) * np.cos(5 * PH) + 0.05 * rng.normal(size=TH.shape)
    pts = np.stack([r * np.sin(TH) * np.cos(PH), r * np.cos(TH), r * np.sin(TH) * np.sin(PH)], -1).reshape(-1, 3)
    v = np.vstack([pts, [[0, 1.1, 0], [0, -1.1, 0]]])
    top, bottom = len(v) - 2, len(v) - 1
    faces = []
    rows, cols = TH.shape
    idx = lambda i, j: i * cols + (j % cols)  # noqa: E731
    for i in range(rows - 1):
        for j in range(cols):
            a, b, c, d = idx(i, j), idx(i, j + 1), idx(i + 1, j + 1), idx(i + 1, j)
            faces += [(a, b, c), (a, c, d)]
    for j in range(cols):
        faces.append((top, idx(0, j + 1), idx(0, j)))
        faces.append((bottom, idx(rows - 1, j), idx(rows - 1, j + 1)))
    return v, np.array(faces)


def test_generated_mesh(core, make_scene):
    rng = np.random.default_rng(2024)
    v, f = blobby_mesh(rng)
    mesh = core.Mesh.parse(obj_text(v, f), "blob.obj")
    assert mesh.triangle_count == len(f)
    v32 = mesh.positions()          # the float32 positions both sides trace
    np.testing.assert_allclose(v32, v, atol=1e-6)
    o, d = rays_around(v.min(0), v.max(0), N_RAYS, rng)
    t_ref, n_ref = reference(v32, f, o, d)
    t, n, _ = make_scene(meshes=[(mesh, [np.eye(4)])]).intersect(o, d)
    compare(t, n, t_ref, n_ref, rtol=2e-5)


def test_random_triangle_soup(core, make_scene):
    """Intersecting, overlapping triangles: the nearest hit is what counts."""
    rng = np.random.default_rng(99)
    centres = rng.uniform(-2, 2, size=(600, 1, 3))
    v = (centres + rng.normal(scale=0.4, size=(600, 3, 3))).reshape(-1, 3)
    f = np.arange(len(v)).reshape(-1, 3)
    mesh = core.Mesh.parse(obj_text(v, f), "soup.obj")
    o, d = rays_around(v.min(0), v.max(0), N_RAYS, rng)
    t_ref, n_ref = reference(mesh.positions(), f, o, d)
    t, n, _ = make_scene(meshes=[(mesh, [np.eye(4)])]).intersect(o, d)
    compare(t, n, t_ref, n_ref, rtol=2e-5)


def test_transformed_instance_matches_transformed_vertices(core, make_scene):
    """An instance placed by a matrix hits where the same mesh with its vertices moved by
    that matrix does."""
    rng = np.random.default_rng(5)
    v, f = blobby_mesh(rng, 24, 48)
    mesh = core.Mesh.parse(obj_text(v, f))
    c, s = np.cos(0.7), np.sin(0.7)
    M = np.array([[c, 0, s, 3.0], [0, 1, 0, -1.0], [-s, 0, c, 2.0]]) @ np.diag([2.0, 0.5, 1.5, 1.0])
    world = mesh.positions().astype(np.float64) @ M[:, :3].T + M[:, 3]
    o, d = rays_around(world.min(0), world.max(0), N_RAYS, rng)
    t_ref, n_ref = reference(world, f, o, d)
    t, n, _ = make_scene(meshes=[(mesh, [M])]).intersect(o, d)
    compare(t, n, t_ref, n_ref, rtol=1e-4)


def read_obj_independently(path):
    v, f = [], []
    with open(path) as fh:
        for line in fh:
            parts = line.split()
            if not parts:
                continue
            if parts[0] == "v":
                v.append([float(x) for x in parts[1:4]])
            elif parts[0] == "f":
                idx = [int(p.split("/")[0]) for p in parts[1:]]
                idx = [i - 1 if i > 0 else len(v) + i for i in idx]
                f += [(idx[0], idx[k], idx[k + 1]) for k in range(1, len(idx) - 1)]
    return np.array(v), np.array(f)


def test_cow(core, make_scene, shared_meshes):
    path = shared_meshes / "cow.obj"
    v, f = read_obj_independently(path)
    mesh = core.Mesh.load(str(path))
    assert (mesh.vertex_count, mesh.triangle_count) == (len(v), len(f)) == (2903, 5804)
    np.testing.assert_array_equal(mesh.triangles(), f)
    np.testing.assert_allclose(mesh.positions(), v, atol=1e-6)
    np.testing.assert_allclose(mesh.bounds, [[-4.44583, -3.63704, -1.70141], [5.99809, 2.75972, 1.70141]],
                               atol=1e-5)
    rng = np.random.default_rng(488)
    o, d = rays_around(v.min(0), v.max(0), N_RAYS, rng)
    t_ref, n_ref = reference(v.astype(np.float32), f, o, d)
    t, n, _ = make_scene(meshes=[(mesh, [np.eye(4)])]).intersect(o, d)
    compare(t, n, t_ref, n_ref, rtol=2e-5)
    # and three instances of it, as the mucho-macho-cows do
    Ms = [np.hstack([np.eye(3) * s, np.array([[x], [0], [0]])]) for s, x in ((1, -20), (0.5, 0), (2, 25))]
    parts = []
    for M in Ms:
        parts.append(v @ M[:, :3].T + M[:, 3])
    world = np.vstack(parts)
    faces = np.vstack([f + k * len(v) for k in range(3)])
    o, d = rays_around(world.min(0), world.max(0), N_RAYS, rng)
    t_ref, n_ref = reference(world, faces, o, d)
    t, n, mat = make_scene(meshes=[(mesh, Ms)]).intersect(o, d)
    compare(t, n, t_ref, n_ref, rtol=1e-4)
    # the material index tells the instances apart: each hit lies in its cow's slab of x
    hit = np.isfinite(t)
    x = (o + d * np.where(hit, t, 0)[:, None])[hit, 0]
    lo = np.array([M[0, 3] - 4.5 * M[0, 0] for M in Ms])
    hi = np.array([M[0, 3] + 6.0 * M[0, 0] for M in Ms])
    k = mat[hit]
    assert ((x >= lo[k] - 1e-3) & (x <= hi[k] + 1e-3)).all()
