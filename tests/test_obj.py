"""The Wavefront OBJ reader (`_core.Mesh.parse` / `Mesh.load`): every face form, negative
indices, polygons, the statements it must tolerate, CRLF files, smooth vs flat shading, and
errors that name the file and the line."""
from __future__ import annotations

import math
import subprocess
import sys
import textwrap

import numpy as np
import pytest

SQUARE_V = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"


def tri_list(mesh):
    return [tuple(int(i) for i in t) for t in mesh.triangles()]


# -- face forms and indices ---------------------------------------------------------------
@pytest.mark.parametrize("face", [
    "f 1 2 3",
    "f 1/1 2/2 3/3",
    "f 1//1 2//2 3//3",
    "f 1/1/1 2/2/2 3/3/3",
    "f 1/3/2 2/1/3 3/2/1",
    "f -4/-3/-1 -3/-2/-2 -2/-1/-3",   # relative to the 4 v, 3 vt, 3 vn before the line
])
def test_face_forms(core, face):
    text = ("v 0 0 0\nv 2 0 0\nv 0 3 0\nv 9 9 9\n"
            "vt 0 0\nvt 1 0\nvt 0 1\n"
            "vn 0 0 1\nvn 0 0 1\nvn 0 0 1\n" + face + "\n")
    m = core.Mesh.parse(text, "forms.obj")
    assert m.vertex_count == 4 and m.triangle_count == 1
    assert tri_list(m) == [(0, 1, 2)]
    np.testing.assert_array_equal(m.positions(), [[0, 0, 0], [2, 0, 0], [0, 3, 0], [9, 9, 9]])
    assert m.has_normals == ("//" in face or face.count("/") == 6)


def test_negative_indices_are_relative_to_the_line(core):
    text = ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\n"
            "v 5 0 0\nv 6 0 0\nv 5 1 0\nf -3 -2 -1\nf -6 -1 -5\n")
    m = core.Mesh.parse(text)
    assert tri_list(m) == [(0, 1, 2), (3, 4, 5), (0, 5, 1)]


def test_number_forms(core):
    m = core.Mesh.parse("v .5 -.5 +1\nv 1e1 2E-1 -3.25e+0\nv 0 0 0 1.0\nf 1 2 3\n")
    np.testing.assert_allclose(m.positions(), [[0.5, -0.5, 1], [10, 0.2, -3.25], [0, 0, 0]], rtol=1e-7)
    np.testing.assert_allclose(m.bounds, [[0, -0.5, -3.25], [10, 0.2, 1]], rtol=1e-7)


# -- polygons ----------------------------------------------------------------------------------
@pytest.mark.parametrize("n", [4, 5, 6, 12, 64, 65, 100])
def test_ngon_fan_triangulation(core, make_scene, n):
    r = 2.0
    ang = 2 * np.pi * np.arange(n) / n
    pts = np.column_stack([r * np.cos(ang), r * np.sin(ang), np.zeros(n)])
    text = "".join(f"v {x:.17g} {y:.17g} {z:.17g}\n" for x, y, z in pts) + "f " + " ".join(map(str, range(1, n + 1))) + "\n"
    m = core.Mesh.parse(text, "ngon.obj")
    assert m.triangle_count == n - 2
    tris = np.asarray(m.triangles())
    # a convex polygon's triangles must cover exactly its area: n/2 r^2 sin(2 pi / n)
    P = np.asarray(m.positions(), dtype=np.float64)[tris]
    areas = 0.5 * np.linalg.norm(np.cross(P[:, 1] - P[:, 0], P[:, 2] - P[:, 0]), axis=1)
    assert areas.sum() == pytest.approx(n / 2 * r * r * math.sin(2 * math.pi / n), rel=1e-5)
    assert (areas > 0).all()
    # and rays anywhere inside the polygon hit it
    sc = make_scene(meshes=[(m, [np.eye(4)])])
    rng = np.random.default_rng(n)
    rr = r * math.cos(math.pi / n) * 0.98 * np.sqrt(rng.uniform(size=300))  # inside the incircle
    th = rng.uniform(0, 2 * np.pi, 300)
    o = np.column_stack([rr * np.cos(th), rr * np.sin(th), np.full(300, 4.0)])
    t, _, _ = sc.intersect(o, np.tile([0.0, 0, -1], (300, 1)))
    np.testing.assert_allclose(t, 4.0, rtol=1e-6)


# -- tolerated lines ---------------------------------------------------------------------------
def test_comments_and_other_statements(core):
    plain = core.Mesh.parse(SQUARE_V + "f 1 2 3 4\n")
    fancy = core.Mesh.parse(textwrap.dedent("""\
        # exported by hand
        mtllib square.mtl
        o square
        g front back

        v 0 0 0 # a trailing comment
          v 1 0 0
        v 1 1 0
        v 0 1 0
        vt 0 0 0
        vt 1 0
        vp 0.5
        usemtl red
        s 1
        s off
        l 1 2
        f 1 2 3 4   # quad
        #f 1 2 3
        """))
    assert tri_list(fancy) == tri_list(plain) == [(0, 1, 2), (0, 2, 3)]
    np.testing.assert_array_equal(fancy.positions(), plain.positions())


def test_crlf_line_ends(core):
    lf = SQUARE_V + "vn 0 0 1\n# c\nf 1//1 2//1 3//1 4//1\n"
    a = core.Mesh.parse(lf)
    b = core.Mesh.parse(lf.replace("\n", "\r\n"))
    assert tri_list(a) == tri_list(b)
    np.testing.assert_array_equal(a.positions(), b.positions())
    assert a.has_normals and b.has_normals
    with pytest.raises(core.ObjError) as e:
        core.Mesh.parse("v 0 0 0\r\nv 1 0 0\r\n\r\nv 0 1 0\r\nf 1 2 7\r\n", "crlf.obj")
    assert e.value.args[:2] == ("crlf.obj", 5)


def test_load_from_file(core, tmp_path):
    p = tmp_path / "sq.obj"
    p.write_bytes((SQUARE_V + "f 1 2 3 4\n").encode())
    m = core.Mesh.load(str(p))
    assert m.triangle_count == 2 and m.vertex_count == 4
    assert m.path == str(p)
    with pytest.raises(Exception) as e:
        core.Mesh.load(str(tmp_path / "absent.obj"))
    assert "absent.obj" in str(e.value)


# -- smooth vs flat ----------------------------------------------------------------------------
QUAD_FLAT = "v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nf 1 2 3 4\n"


def quad_smooth(a_deg):
    s, c = math.sin(math.radians(a_deg)), math.cos(math.radians(a_deg))
    return (f"v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nvn {-s!r} 0 {c!r}\nvn {s!r} 0 {c!r}\n"
            "f 1//1 2//2 3//2 4//1\n")


def render_quad(write, obj_text, size=16, fovy=30.0):
    from raytracer.api import render

    write("quad.obj", obj_text)
    scene = write("quad.lua", f"""
        local root = gr.node('root')
        local q = gr.mesh('q', 'quad.obj')
        q:set_material(gr.material({{1, 1, 1}}, {{0, 0, 0}}, 1))
        root:add_child(q)
        local sun = gr.light({{0, 0, 1000000}}, {{1, 1, 1}}, {{1, 0, 0}})
        gr.render(root, 'quad.png', {size}, {size}, {{0, 0, 3}}, {{0, 0, -1}}, {{0, 1, 0}}, {fovy},
                  {{0, 0, 0}}, {{sun}})
    """)
    return render(scene)


def test_flat_quad_is_evenly_lit(write):
    img = render_quad(write, QUAD_FLAT)
    # n = +z, l = +z (the light is a million units up): kd * n.l = 1 everywhere
    np.testing.assert_allclose(img, 1.0, atol=1e-4)


def test_smooth_quad_interpolates_vertex_normals(write):
    a = 60.0
    size, fovy = 16, 30.0
    img = render_quad(write, quad_smooth(a), size, fovy)
    # pixel centre i -> x on the quad (eye 3 units away, vertical fov 30, square image)
    x = 3 * (2 * (np.arange(size) + 0.5) / size - 1) * math.tan(math.radians(fovy / 2))
    # the barycentric blend of the two vertex normals is (x sin a, 0, cos a) before normalising
    s, c = math.sin(math.radians(a)), math.cos(math.radians(a))
    expected = c / np.sqrt((x * s) ** 2 + c * c)
    for ch in range(3):
        np.testing.assert_allclose(img[:, :, ch], np.tile(expected, (size, 1)), atol=2e-4)
    assert img[:, 0, 0].max() < img[:, size // 2, 0].min()   # darker towards the sides


def test_smooth_normals_do_not_change_the_hit(core, make_scene):
    """Shading normals are for shading: the surface and its geometric normal stay the
    triangle's."""
    smooth = core.Mesh.parse(quad_smooth(60))
    flat = core.Mesh.parse(QUAD_FLAT)
    assert smooth.has_normals and not flat.has_normals
    o = np.array([[-0.9, 0.3, 2], [0.0, 0.0, 2], [0.7, -0.6, 2]])
    d = np.tile([0.0, 0, -1], (3, 1))
    ts, ns, _ = make_scene(meshes=[(smooth, [np.eye(4)])]).intersect(o, d)
    tf, nf, _ = make_scene(meshes=[(flat, [np.eye(4)])]).intersect(o, d)
    np.testing.assert_allclose(ts, 2.0, rtol=1e-6)
    np.testing.assert_allclose(tf, 2.0, rtol=1e-6)
    np.testing.assert_allclose(nf, np.tile([0, 0, 1.0], (3, 1)), atol=1e-6)
    np.testing.assert_allclose(ns, nf, atol=1e-6)


def test_face_with_normals_on_some_corners_only():
    """Either an ObjError at the face's line or a hit: never a crash. Run in a child
    process because the failure mode is a segfault."""
    code = textwrap.dedent("""
        import numpy as np
        from raytracer import _core
        text = "v -1 -1 0\\nv 1 -1 0\\nv 0 1 0\\nvn 0 0 1\\nf 1//1 2 3\\n"
        try:
            m = _core.Mesh.parse(text, "mixed.obj")
        except _core.ObjError as e:
            print("OBJERROR", e.args[1])
            raise SystemExit(0)
        s = _core.Scene()
        s.add_mesh_instances(m, np.eye(4)[None, :3], np.zeros(1, np.int32))
        s.set_materials([_core.Material()])
        s.commit()
        t, n, mat = s.intersect(np.array([[0.0, 0, 3]]), np.array([[0.0, 0, -1]]))
        print("HIT", float(t[0]))
    """)
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, f"child died with status {r.returncode}: {r.stderr[-500:]}"
    out = r.stdout.split()
    # Embree's robust triangle test rounds t in float32: within 1e-6 relative of 3.
    assert out == ["OBJERROR", "5"] or (out[0] == "HIT" and abs(float(out[1]) - 3.0) < 3e-6), out


# -- bad files ---------------------------------------------------------------------------------
BAD = [
    # (id, text, line, words the message must contain)
    ("vertex index out of range", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n\n# ok so far\nf 1 2 4\n", 7, ["4"]),
    ("negative index out of range", "v 0 0 0\nv 1 0 0\nf 1 2 -1\nv 0 1 0\nf -1 -2 -4\n", 5, ["-4"]),
    ("normal index out of range", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 3//2\n", 5, ["2"]),
    ("texture index out of range", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/2 3/1\n", 5, ["2"]),
    ("index 0", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n", 4, ["0"]),
    ("two-vertex face", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2\n", 5, ["3"]),
    ("non-number coordinate", "v 0 0 0\nv 1 zero 0\nv 0 1 0\nf 1 2 3\n", 2, ["zero"]),
    ("missing coordinate", "v 0 0 0\nv 1 0\nv 0 1 0\nf 1 2 3\n", 2, []),
    ("non-number normal", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 one\nf 1 2 3\n", 4, ["one"]),
    ("bad face corner", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 three\n", 4, ["three"]),
]


@pytest.mark.parametrize("text,line,words", [b[1:] for b in BAD], ids=[b[0] for b in BAD])
def test_bad_file_names_the_line(core, text, line, words):
    with pytest.raises(core.ObjError) as e:
        core.Mesh.parse(text, "bad.obj")
    assert isinstance(e.value, ValueError)
    path, at, message = e.value.args
    assert (path, at) == ("bad.obj", line), message
    assert isinstance(message, str) and message
    for w in words:
        assert w in message


@pytest.mark.parametrize("text", ["", "# nothing\n", "v 0 0 0\nv 1 0 0\nv 0 1 0\n", "v 0 0 0\nl 1 1\n"],
                         ids=["empty", "comment only", "vertices only", "lines only"])
def test_no_faces(core, text):
    with pytest.raises(core.ObjError) as e:
        core.Mesh.parse(text, "none.obj")
    path, at, message = e.value.args
    assert path == "none.obj"
    assert "face" in message
    assert 0 <= at <= max(1, text.count("\n"))


def test_bad_file_on_disk_names_its_path(core, tmp_path):
    p = tmp_path / "broken.obj"
    p.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 3 x\n")
    with pytest.raises(core.ObjError) as e:
        core.Mesh.load(str(p))
    assert e.value.args[:2] == (str(p), 5)


def test_coordinate_beyond_float_range(core):
    with pytest.raises(core.ObjError) as e:
        core.Mesh.parse("v 0 0 0\nv 1e40 0 0\nv 0 1 0\nf 1 2 3\n", "huge.obj")
    assert e.value.args[:2] == ("huge.obj", 2)


def test_normals_are_stored_in_the_order_the_triangles_first_use_them(core):
    """A mesh's vn are renumbered by first use (shapes/mesh.h order_normals_by_use), so a
    large mesh's neighbouring hits read neighbouring normals; every corner keeps the value
    the file gave it, and a vn no face uses goes last."""
    vn = [(0, 0, 1), (0, 0.6, 0.8), (0.6, 0, 0.8), (1, 0, 0)]
    text = ("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\n" + "".join(f"vn {x} {y} {z}\n" for x, y, z in vn)
            + "f 1//3 2//2 3//3\nf 2//1 4//2 3//3\n")
    m = core.Mesh.parse(text, "n.obj")
    n, idx = m.normals(), m.normal_index()
    corners = np.array([[vn[2], vn[1], vn[2]], [vn[0], vn[1], vn[2]]], np.float32)
    np.testing.assert_array_equal(n[idx], corners)
    np.testing.assert_array_equal(idx, [[0, 1, 0], [2, 1, 0]])
    np.testing.assert_array_equal(n[3], np.float32(vn[3]))
