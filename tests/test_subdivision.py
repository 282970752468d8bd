"""gr.mesh(name, file, {subdivide = 'catmull-clark' | 'loop', level = n}): subdivision
surfaces (ext/shapes/subdivision.h). The limit points of a cube, an octahedron and a
tetrahedron against values worked out by hand from the limit masks; limit points and normals
that do not depend on the level they were computed at; limit normals against the surface's
own limit points around them; boundaries on the cubic B-spline of the boundary polygon;
texture coordinates refined linearly; an open mesh rendered; the same bits at any thread
count; and the option's one-line errors."""
from __future__ import annotations

import numpy as np
import pytest

from raytracer import _core

# The cube [-1, 1]^3, faces counter-clockwise seen from outside.
CUBE = """v -1 -1 -1\nv 1 -1 -1\nv 1 1 -1\nv -1 1 -1\nv -1 -1 1\nv 1 -1 1\nv 1 1 1\nv -1 1 1
f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8
"""
CUBE_FACE_AXES = [(0, 0, -1), (0, 0, 1), (0, -1, 0), (1, 0, 0), (0, 1, 0), (-1, 0, 0)]
OCTAHEDRON = """v 1 0 0\nv -1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\nv 0 0 -1
f 1 3 5\nf 3 2 5\nf 2 4 5\nf 4 1 5\nf 3 1 6\nf 2 3 6\nf 4 2 6\nf 1 4 6
"""
TETRAHEDRON = """v 1 1 1\nv 1 -1 -1\nv -1 1 -1\nv -1 -1 1\nf 1 2 3\nf 1 4 2\nf 1 3 4\nf 2 4 3\n"""
RENDER = "gr.render(root, 'x.png', 4, 4, {0, 0, 10}, {0, 0, -1}, {0, 1, 0}, 50, {0, 0, 0}, {})\n"


def subdivided(text, scheme, level, name="m.obj"):
    return _core.Mesh.parse(text, name, polygons=True).subdivided(scheme, level)


def normals_of(mesh):
    """Each vertex's normal: the subdivided mesh gives every corner of a vertex the same one
    (its normals are stored in the order the triangles first use them, not by vertex)."""
    n, idx, tri = mesh.normals(), mesh.normal_index(), mesh.triangles()
    out = np.zeros((len(mesh.positions()), 3), n.dtype)
    out[tri.ravel()] = n[idx.ravel()]
    np.testing.assert_array_equal(out[tri], n[idx])  # one normal a vertex
    return out


def grid(n, height, triangles=False):
    """An open n x n grid of unit quads over [0, n]^2, z = height(x, y), faces counter-
    clockwise from +z; with `triangles` each quad cut in two along alternate diagonals (n
    even: each of the four corners then has a single triangle). Returns the OBJ text and
    the four sides as lists of points, each from its corner to the next counter-clockwise."""
    v = [(i, j, height(i, j)) for j in range(n + 1) for i in range(n + 1)]
    at = lambda i, j: j * (n + 1) + i + 1   # noqa: E731
    faces = []
    for j in range(n):
        for i in range(n):
            q = [at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)]
            cut = [[q[0], q[1], q[3]], [q[1], q[2], q[3]]] if (i + j) % 2 == 0 else [q[:3], [q[0], q[2], q[3]]]
            faces += cut if triangles else [q]
    text = "".join(f"v {x} {y} {z}\n" for x, y, z in v) + "".join("f " + " ".join(map(str, f)) + "\n" for f in faces)
    sides = [[(i, 0) for i in range(n + 1)], [(n, j) for j in range(n + 1)], [(n - i, n) for i in range(n + 1)],
             [(0, n - j) for j in range(n + 1)]]
    return text, [np.array([v[at(i, j) - 1] for i, j in side], float) for side in sides]


def test_catmull_clark_cube_limit_points_against_the_limit_masks():
    """The Catmull-Clark limit of a control vertex of valence n whose faces are quads is
    (n^2 v + 4 sum(e_j) + sum(f_j)) / (n (n + 5)), e_j its edge neighbours and f_j the far
    corners of its quads (Halstead, Kass and DeRose 1993; n = 4: the bicubic B-spline's
    (1, 4, 1) x (1, 4, 1) / 36).
    Corner (1, 1, 1), n = 3: edge neighbours (-1, 1, 1), (1, -1, 1), (1, 1, -1) sum to (1, 1, 1);
    far corners (-1, -1, 1), (-1, 1, -1), (1, -1, -1) sum to -(1, 1, 1); so the limit is
    (9 + 4 - 1) (1, 1, 1) / 24 = (1/2, 1/2, 1/2), and every corner goes to half its position.
    Face centre of the top face z = 1: after one step its face point (0, 0, 1) is a regular
    vertex (n = 4). Its edge neighbours are the step's edge points of the top face's edges,
    each (two ends + two face points) / 4: for the edge (1, 1, 1)-(-1, 1, 1), with face points
    (0, 0, 1) and (0, 1, 0), that is (0, 3/4, 3/4); the four have z = 3/4. Its far corners are
    the step's vertex points of the top face's corners, (Q + 2R + (n - 3) v) / n with n = 3:
    Q = mean of the face points (1, 0, 0), (0, 1, 0), (0, 0, 1) = (1, 1, 1) / 3, R = mean of
    the edge midpoints (0, 1, 1), (1, 0, 1), (1, 1, 0) = (2, 2, 2) / 3, so (5/9)(1, 1, 1): z = 5/9.
    Limit z = (16 * 1 + 4 * 4 * 3/4 + 4 * 5/9) / 36 = (28 + 20/9) / 36 = 68/81.
    The normals are the cube's symmetry axes there: (1, 1, 1)/sqrt(3) and the face's axis."""
    for level in (1, 2, 4):
        m = subdivided(CUBE, "catmull-clark", level)
        p, n = m.positions(), normals_of(m)
        corners = np.array([[float(c) for c in line.split()[1:]] for line in CUBE.splitlines() if line[:2] == "v "])
        np.testing.assert_allclose(p[:8], corners / 2, atol=1e-6)
        np.testing.assert_allclose(n[:8], corners / np.sqrt(3), atol=1e-6)
        # level 1 numbers its vertices: the 8 corners, one an edge (12), one a face (6)
        for f, axis in enumerate(CUBE_FACE_AXES):
            np.testing.assert_allclose(p[8 + 12 + f], np.array(axis) * 68 / 81, atol=1e-6)
            np.testing.assert_allclose(n[8 + 12 + f], axis, atol=1e-6)
        assert m.triangle_count == 24 * 4 ** (level - 1) * 2


def test_loop_limit_points_against_the_limit_masks():
    """Loop's limit of a vertex of valence n is (1 - n chi) v + chi sum(e_j), chi =
    1 / (n + 3 / (8 beta)), beta = (5/8 - (3/8 + cos(2 pi / n) / 4)^2) / n (Loop 1987).
    Octahedron, n = 4: beta = (5/8 - 9/64) / 4 = 31/256, 3 / (8 beta) = 96/31, chi = 31/220;
    the four neighbours of (0, 0, 1) sum to 0, so its limit is (1 - 124/220) (0, 0, 1) = (24/55) (0, 0, 1).
    Tetrahedron, n = 3: beta = 3/16, chi = 1/5; the other three vertices sum to -v, so the
    limit is (1 - 3/5) v - v / 5 = v / 5."""
    oct_vertices = np.array([(1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1)], float)
    tet_vertices = np.array([(1, 1, 1), (1, -1, -1), (-1, 1, -1), (-1, -1, 1)], float)
    for level in (1, 3):
        m = subdivided(OCTAHEDRON, "loop", level)
        np.testing.assert_allclose(m.positions()[:6], oct_vertices * 24 / 55, atol=1e-6)
        np.testing.assert_allclose(normals_of(m)[:6], oct_vertices, atol=1e-6)
        assert m.triangle_count == 8 * 4**level
        t = subdivided(TETRAHEDRON, "loop", level)
        np.testing.assert_allclose(t.positions()[:4], tet_vertices / 5, atol=1e-6)
        np.testing.assert_allclose(normals_of(t)[:4], tet_vertices / np.sqrt(3), atol=1e-6)


# A lumpy closed mesh: a cube with two corners pulled out, two sides made pentagons by a
# vertex on an edge, and the top cut into three quads round a vertex of valence 3; and a
# lumpy open one. The checks below hold for any mesh.
LUMPY = """v -1 -1 -1\nv 1 -1 -1\nv 1.3 1.2 -1\nv -1 1 -1\nv -1 -1 1\nv 1 -1 1\nv 1.6 1.5 1.7\nv -1 1 1
v 0 0 1.4\nv 0 1 1.1\nv 1.2 0.2 1.2
f 1 4 3 2\nf 1 2 6 5\nf 2 3 7 11 6\nf 3 4 8 10 7\nf 4 1 5 8\nf 5 6 11 9\nf 9 11 7 10\nf 5 9 10 8
"""


def half_fan(m, triangles):
    """A boundary vertex (vertex 1) with m faces round it in a half disc, lumpy: quads
    (v, e_k, d_k, e_k+1), or triangles (v, e_k, e_k+1) and (e_k, d_k, e_k+1) beyond them."""
    ang = np.pi * np.arange(m + 1) / m
    e = [(np.cos(a), np.sin(a), 0.2 * np.sin(3 * a + m)) for a in ang]
    d = [(1.9 * np.cos(a + np.pi / (2 * m)), 1.9 * np.sin(a + np.pi / (2 * m)), 0.3 * np.cos(2 * a)) for a in ang[:-1]]
    pts = [(0.0, 0.0, 0.1), *e, *d]
    E = lambda k: 2 + k   # noqa: E731
    D = lambda k: 3 + m + k   # noqa: E731
    faces = []
    for k in range(m):
        faces += ([(1, E(k), E(k + 1)), (E(k), D(k), E(k + 1))] if triangles else [(1, E(k), D(k), E(k + 1))])
    return "".join(f"v {x} {y} {z}\n" for x, y, z in pts) + "".join("f " + " ".join(map(str, f)) + "\n" for f in faces)


def lumpy_open(triangles):
    text, _ = grid(4, lambda i, j: 0.3 * np.sin(1.3 * i + 0.4 * j * j), triangles)
    return text


OPEN_MESHES = [("catmull-clark", lumpy_open(False)), ("loop", lumpy_open(True))] + [
    (scheme, half_fan(m, scheme == "loop")) for m in (2, 3, 4, 5) for scheme in ("catmull-clark", "loop")]


@pytest.mark.parametrize("scheme, text", [("catmull-clark", LUMPY), *OPEN_MESHES,
                                          ("loop", OCTAHEDRON.replace("v 1 0 0", "v 1.5 0.2 0.3"))])
def test_limit_points_and_normals_do_not_depend_on_the_level(scheme, text):
    """A vertex's limit is where the surface is, whichever level it is computed from: the
    masks at level 1 and at level 4 must agree on every vertex level 1 has (vertex numbers
    are kept). If the limit or tangent masks did not belong to the refinement rules, they
    would not."""
    a, b = subdivided(text, scheme, 1), subdivided(text, scheme, 4)
    k = a.vertex_count
    np.testing.assert_allclose(b.positions()[:k], a.positions(), atol=2e-6)
    np.testing.assert_allclose(normals_of(b)[:k], normals_of(a), atol=2e-5)


@pytest.mark.parametrize("scheme, text", [("catmull-clark", LUMPY), *OPEN_MESHES])
def test_limit_normals_are_normal_to_the_limit_surface_around_them(scheme, text):
    """The limit points next to a vertex at a high level are on the same surface a short
    way off: the mask normal must be that of the fan of chords to them (the sum of the cross
    products of its triangles), and more nearly so the closer they are (level 6 against 3,
    where a wrong tangent mask stays off). One exception: with these rules (Catmull-Clark's
    and Loop's own on boundaries, as OpenSubdiv's and Embree's) the limit surface has no
    tangent plane at a boundary vertex of 4 or more quads (the fan's vertex 1 here), where
    the eigenvalue across the boundary and the next one inside both exceed the one along it
    (Zorin); its normal is the plane of the boundary's tangent and the leading one across,
    and the test leaves it out."""
    worst = []
    for level in (3, 6):
        m = subdivided(text, scheme, level)
        p, n, tri = m.positions().astype(float), normals_of(m).astype(float), m.triangles()
        fan = np.zeros_like(p)
        for a, b, c in ((0, 1, 2), (1, 2, 0), (2, 0, 1)):
            np.add.at(fan, tri[:, a], np.cross(p[tri[:, b]] - p[tri[:, a]], p[tri[:, c]] - p[tri[:, a]]))
        fan /= np.linalg.norm(fan, axis=1, keepdims=True)
        angle = np.degrees(np.arccos(np.clip((fan * n).sum(1), -1, 1)))
        if scheme == "catmull-clark" and text.startswith("v 0.0 0.0 0.1") and text.count("\nf") >= 4:
            angle = angle[1:]
        worst.append(angle.max())
    assert worst[0] < 8 and worst[1] < 0.7 * worst[0], worst


@pytest.mark.parametrize("scheme", ["catmull-clark", "loop"])
def test_boundaries_follow_the_cubic_b_spline_of_the_boundary_polygon(scheme):
    """The boundary rules (edge points at midpoints, boundary vertices (a + 6v + b) / 8, a
    corner of one face kept) are the uniform cubic B-spline's, with each corner P0 ending its
    side as if the side's polygon ran on to 2 P0 - P1 (then (2 P0 - P1 + 6 P0 + P1) / 8 = P0:
    the corner stays; and the new phantom, the midpoint of (2 P0 - P1, P0), is again 2 P0' - P1').
    So the limit surface's boundary is, side by side, that B-spline of the boundary polygon,
    whatever is inside. At level L every boundary vertex of the result must be the B-spline
    at a parameter j / 2^L of a span, and every such point a vertex."""
    level = 3
    text, sides = grid(4, lambda i, j: 0.5 * ((i * 7 + j * 3) % 4) - 0.3 * i * j / 4, scheme == "loop")
    m = subdivided(text, scheme, level)
    tri = m.triangles()
    edges = np.sort(np.concatenate([tri[:, [0, 1]], tri[:, [1, 2]], tri[:, [2, 0]]]), axis=1)
    keys, counts = np.unique(edges, axis=0, return_counts=True)
    got = m.positions()[np.unique(keys[counts == 1])].astype(float)
    t = np.arange(2**level) / 2**level
    basis = np.stack([(1 - t) ** 3, 3 * t**3 - 6 * t**2 + 4, -3 * t**3 + 3 * t**2 + 3 * t + 1, t**3], 1) / 6
    want = []
    for side in sides:
        q = np.concatenate([[2 * side[0] - side[1]], side, [2 * side[-1] - side[-2]]])
        want += [basis @ q[i:i + 4] for i in range(len(side) - 1)]   # spans from side[i] to side[i + 1]
    want = np.concatenate(want)
    assert len(got) == len(want) == 4 * 4 * 2**level
    dist = np.linalg.norm(got[:, None] - want[None], axis=2)
    assert dist.min(1).max() < 1e-5 and dist.min(0).max() < 1e-5
    for side in sides:   # the corners stay
        assert np.linalg.norm(got - side[0], axis=1).min() < 1e-6


def test_a_flat_open_mesh_keeps_its_plane_and_faces_one_way():
    """A flat open grid subdivides to a flat patch whose normals (boundary ones included:
    the boundary tangent masks) are the plane's, on the side its faces wind round."""
    for scheme, tris in (("catmull-clark", False), ("loop", True)):
        text, _ = grid(4, lambda i, j: 0.0, tris)
        m = subdivided(text, scheme, 2)
        np.testing.assert_allclose(m.positions()[:, 2], 0, atol=1e-7)
        np.testing.assert_allclose(normals_of(m), np.tile([0, 0, 1], (m.vertex_count, 1)), atol=1e-6)


def test_texture_coordinates_are_refined_linearly_in_each_face():
    text = "v 0 0 0\nv 2 0 0\nv 2 2 0\nv 0 2 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nf 1/1 2/2 3/3 4/4\n"
    m = subdivided(text, "catmull-clark", 2)
    s = _core.Scene()
    s.add_mesh_instances(m, np.eye(4)[None, :3], np.zeros(1, np.int32))
    s.set_materials([_core.Material()])
    s.commit()
    # the (u, v) of a hit is interpolated from corners at k / 4: a point of the limit patch
    # seen from above has the bilinear (u, v) of the face it is in, within a sub-face's span
    xy = np.array([[1.0, 1.0], [0.9, 1.1], [1.2, 0.8]])
    o = np.concatenate([xy, np.full((3, 1), 5.0)], axis=1)
    info = s.surface_info(o, np.tile([0.0, 0, -1], (3, 1)))
    np.testing.assert_allclose(info["uv"][0], [0.5, 0.5], atol=1e-6)   # the centre maps to the centre
    assert np.all(np.abs(info["uv"][1:] - 0.5) < 0.25)


def scene_file(tmp_path, obj_text, options, name="s.lua", extra=""):
    (tmp_path / "m.obj").write_text(obj_text)
    p = tmp_path / name
    p.write_text(f"root = gr.node('root')\nlocal m = gr.mesh('m', 'm.obj', {options})\nroot:add_child(m)\n" + extra
                 + RENDER)
    return p


def test_the_option_through_gr_mesh(tmp_path, load):
    job = load(str(scene_file(tmp_path, CUBE, "{subdivide = 'catmull-clark', level = 2}")))[0]
    (mesh,) = [g.mesh for g in job.flat.mesh_groups]
    assert mesh.triangle_count == 24 * 4 * 2 and mesh.has_normals
    np.testing.assert_allclose(np.abs(mesh.positions()[:8]), 0.5, atol=1e-6)
    job = load(str(scene_file(tmp_path, CUBE, "{subdivide = 'catmull-clark'}")))[0]   # level 3 by default
    assert job.flat.mesh_groups[0].mesh.triangle_count == 24 * 4**2 * 2


@pytest.mark.parametrize("obj, options, message", [
    (CUBE, "{subdivide = 'doo-sabin'}", "options.subdivide: 'catmull-clark' or 'loop' expected, got the string 'doo-sabin'"),
    (CUBE, "{subdivide = 1}", "options.subdivide: 'catmull-clark' or 'loop' expected, got the number 1"),
    (CUBE, "{subdivide = 'loop', level = 9}", "options.level: a whole number from 1 to 8 expected, got the number 9"),
    (CUBE, "{subdivide = 'loop', level = 0}", "options.level: a whole number from 1 to 8 expected, got the number 0"),
    (CUBE, "{subdivide = 'loop', level = 1.5}", "a whole number from 1 to 8 expected, got the number 1.5"),
    (CUBE, "{level = 2}", "options.level: subdivide = 'catmull-clark' or 'loop' expected beside it, got level alone"),
    (CUBE, "{subdivide = 'loop', smooth = true}", "options.smooth: false or nothing expected with subdivide (a subdivided mesh is shaded with its limit surface's normals), got true"),
    (CUBE, "{subdivde = 'loop'}", "unknown field 'subdivde' (did you mean 'subdivide'?)"),
])
def test_bad_options_are_one_line_errors(tmp_path, run_rt, obj, options, message):
    scene_file(tmp_path, obj, options)
    r = run_rt("s.lua", cwd=tmp_path)
    assert r.returncode == 2 and r.stderr.startswith("s.lua:2: gr.mesh: ") and message in r.stderr, r.stderr
    assert r.stderr.count("\n") == 1 and "Traceback" not in r.stderr


@pytest.mark.parametrize("obj, scheme, where, message", [
    (CUBE, "loop", "m.obj:9: ", "subdivide = 'loop' needs triangles, and this face has 4 corners"),
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 2 4\nf 2 1 4\n", "loop", "m.obj:7: ",
     "this face shares the edge from vertex 1 to vertex 2 with two other faces (lines 5 and 6)"),
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 2 4 3\nf 3 4 2\n", "loop", "m.obj:7: ", "two other faces"),
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 2 3 4\n", "catmull-clark", "m.obj:6: ",
     "this face runs along the edge from vertex 2 to vertex 3 the same way as the face on line 5"),
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 2 0 0\nv 2 1 0\nf 1 2 3 2\n", "catmull-clark", "m.obj:6: ", "uses vertex 2 twice"),
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\nv -1 0 0\nv 0 -1 0\nf 1 2 3\nf 1 4 5\n", "loop", "m.obj:6: ",
     "this face's vertex 1 is a point where faces meet without sharing an edge around it"),
])
def test_meshes_that_cannot_be_subdivided_name_the_face(tmp_path, run_rt, obj, scheme, where, message):
    scene_file(tmp_path, obj, f"{{subdivide = '{scheme}', level = 1}}")
    r = run_rt("s.lua", cwd=tmp_path)
    assert r.returncode == 2 and r.stderr.startswith(where) and message in r.stderr, r.stderr
    assert "(OBJ file loaded by gr.mesh at s.lua:2)" in r.stderr and r.stderr.count("\n") == 1


def test_a_level_too_big_for_memory_is_refused(tmp_path, run_rt, monkeypatch):
    monkeypatch.setenv("RT_MEMORY_LIMIT", "64M")
    scene_file(tmp_path, CUBE, "{subdivide = 'catmull-clark', level = 8}")
    r = run_rt("s.lua", cwd=tmp_path)
    assert r.returncode == 2 and r.stderr.startswith("s.lua:2: gr.mesh: 'm.obj' subdivided at level 8 "), r.stderr
    assert "(786,432 triangles) needs about" in r.stderr and r.stderr.count("\n") == 1


def test_an_open_subdivided_mesh_renders_and_the_threads_give_the_same_bits(tmp_path):
    """An open lumpy sheet, seen from above, fills the middle of the image with smoothly
    varying shading and no holes; --threads 1 and 2 agree to the bit."""
    from raytracer.api import render
    text, _ = grid(4, lambda i, j: 0.3 * np.sin(1.3 * i + 0.4 * j * j))
    (tmp_path / "sheet.obj").write_text(text)
    scene = tmp_path / "sheet.lua"
    scene.write_text("root = gr.node('root')\nlocal m = gr.mesh('m', 'sheet.obj', {subdivide = 'catmull-clark'})\n"
                     "m:translate(-2, -2, 0)\nm:set_material(gr.material({0.8, 0.8, 0.8}, {0, 0, 0}, 1))\n"
                     "root:add_child(m)\n"
                     "gr.render(root, 'x.png', 64, 64, {0, 0, 6}, {0, 0, -1}, {0, 1, 0}, 30, {0, 0, 0}, "
                     "{gr.light({1, 2, 8}, {1, 1, 1}, {1, 0, 0})})\n")
    one = render(str(scene), threads=1)
    two = render(str(scene), threads=2)
    assert np.array_equal(one, two)
    lum = one[..., :3].mean(-1)
    middle = lum[24:40, 24:40]
    assert middle.min() > 0.2   # the sheet is there, lit, in the middle: no holes
    assert np.abs(np.diff(middle, axis=0)).max() < 0.1 and np.abs(np.diff(middle, axis=1)).max() < 0.1


def test_the_inline_form_says_subdivision_is_for_files(tmp_path, run_rt):
    (tmp_path / "s.lua").write_text("local m = gr.mesh('m', {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {{0, 1, 2}}, "
                                    "{subdivide = 'loop'})\n")
    r = run_rt("s.lua", cwd=tmp_path)
    assert r.returncode == 2 and r.stderr.startswith("s.lua:1: gr.mesh: argument 4 (options): subdivide and level "
                                                     "expected only for a mesh read from an OBJ file"), r.stderr
