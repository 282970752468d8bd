"""gr.mesh(name, file, {smooth=true}): generated angle-weighted vertex normals for faces
without vn, checked against normals worked out by hand, and the option's errors."""
from __future__ import annotations

import numpy as np
import pytest

from raytracer import _core
from raytracer.errors import RtError

OCTAHEDRON = """v 1 0 0\nv -1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\nv 0 0 -1
f 1 3 5\nf 3 2 5\nf 2 4 5\nf 4 1 5\nf 3 1 6\nf 2 3 6\nf 4 2 6\nf 1 4 6
"""
# A cube corner cut unevenly: the +x face as one triangle at the corner, the +y face as two,
# the +z face as three. Area weighting would lean towards +x; angle weighting gives each
# face 90 degrees in total, so the corner's normal is (1, 1, 1) / sqrt(3) whatever the cut.
CORNER = """v 0 0 0\nv 0 -1 0\nv 0 0 -1\nv -1 0 0\nv -1 0 -0.5\nv 0 0 1\nv 0 -0.5 -1
f 1 2 3\nf 1 3 5\nf 1 5 4\nf 1 6 2\nf 1 4 6
"""


def vertex_normal(mesh, v):
    n, idx, tri = mesh.normals(), mesh.normal_index(), mesh.triangles()
    rows = np.argwhere(tri == v)
    got = {tuple(np.round(n[idx[r, c]], 6)) for r, c in rows}
    assert len(got) == 1
    return np.array(got.pop())


def test_octahedron_vertex_normals_point_along_the_vertices():
    m = _core.Mesh.parse(OCTAHEDRON, "oct.obj").with_smooth_normals()
    for v, p in enumerate([(1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1)]):
        np.testing.assert_allclose(vertex_normal(m, v), p, atol=1e-6)


def test_angle_weighting_ignores_how_faces_are_cut():
    tri = np.array([[1, 2, 3], [1, 3, 5], [1, 5, 4], [1, 6, 2], [1, 4, 6]]) - 1
    pos = np.array([[0, 0, 0], [0, -1, 0], [0, 0, -1], [-1, 0, 0], [-1, 0, -0.5], [0, 0, 1], [0, -0.5, -1]], float)
    # independent: accumulate angle * unit face normal in numpy
    acc = np.zeros(3)
    for a, b, c in tri:
        n = np.cross(pos[b] - pos[a], pos[c] - pos[a])
        e1, e2 = pos[b] - pos[a], pos[c] - pos[a]
        ang = np.arccos(e1 @ e2 / np.linalg.norm(e1) / np.linalg.norm(e2))
        acc += ang * n / np.linalg.norm(n)
    m = _core.Mesh.parse(CORNER, "corner.obj").with_smooth_normals()
    np.testing.assert_allclose(vertex_normal(m, 0), acc / np.linalg.norm(acc), atol=1e-6)


def test_faces_with_their_own_vn_keep_them():
    text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nvn 0 0.6 0.8\nf 1//1 2//1 3//1\nf 2 4 3\n"
    m = _core.Mesh.parse(text, "two.obj").with_smooth_normals()
    n, idx = m.normals(), m.normal_index()
    np.testing.assert_allclose(n[idx[0]], [[0, 0.6, 0.8]] * 3, atol=1e-7)
    np.testing.assert_allclose(n[idx[1]], [[0, 0, 1]] * 3, atol=1e-7)


def test_smooth_option_through_gr_and_its_errors(tmp_path):
    from raytracer.api import load
    (tmp_path / "oct.obj").write_text(OCTAHEDRON)
    good = tmp_path / "good.lua"
    good.write_text("local a = gr.mesh('a', 'oct.obj', {smooth=true})\nlocal b = gr.mesh('b', 'oct.obj')\n"
                    "local r = gr.node('r')\nr:add_child(a)\nr:add_child(b)\n"
                    "gr.render(r, 'x.png', 4, 4, {0,0,5}, {0,0,-1}, {0,1,0}, 50, {0,0,0}, {})\n")
    job = load(str(good))[0]
    meshes = [g.mesh for g in job.flat.mesh_groups]
    assert len(meshes) == 2 and sorted(m.has_normals for m in meshes) == [False, True]
    for opts, frag in [("{smoth=true}", "did you mean 'smooth'"), ("{smooth='yes'}", "true or false expected")]:
        bad = tmp_path / "bad.lua"
        bad.write_text(f"local a = gr.mesh('a', 'oct.obj', {opts})\n")
        with pytest.raises(RtError) as e:
            load(str(bad))
        assert ":1: " in str(e.value) and frag in str(e.value), str(e.value)
