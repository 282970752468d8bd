"""The older course API (docs/gr-api.md "The older course API"): gr.mesh(name, vertices,
faces) with the mesh inline and 0-based faces, and the read-only io.open / io.lines and
string.gfind that course helpers such as readobj.lua use. The scenes here are written in
that older style; expected images come from the same mesh given as an OBJ file, and the
dodecahedron's coverage from its own projected silhouette (numpy)."""
from __future__ import annotations

import itertools
import math
import os

import numpy as np
import pytest

from raytracer.errors import RtError

PHI = (1 + math.sqrt(5)) / 2
W = H = 48
EYE_Z, FOVY = 6.0, 40.0
# White where the mesh is, black elsewhere: kd 1 under ambient 1, no lights, black background.
RENDER = (f"gr.render(root, 'x.png', {W}, {H}, {{0, 0, {EYE_Z}}}, {{0, 0, -1}}, {{0, 1, 0}}, {FOVY}, {{1, 1, 1}}, {{}},"
          " {background = {0, 0, 0}})")
WHITE = "local white = gr.material({1, 1, 1}, {0, 0, 0}, 1)\nlocal root = gr.node('root')\n"
CUBE_V = [(-1, -1, -1), (1, -1, -1), (1, 1, -1), (-1, 1, -1), (-1, -1, 1), (1, -1, 1), (1, 1, 1), (-1, 1, 1)]
CUBE_F = [(0, 3, 2, 1), (4, 5, 6, 7), (0, 1, 5, 4), (1, 2, 6, 5), (2, 3, 7, 6), (3, 0, 4, 7)]


def dodecahedron(turn_deg=(20.0, 35.0)) -> tuple[np.ndarray, list[list[int]]]:
    """The regular dodecahedron: the cube's corners (+-1, +-1, +-1) and the cyclic
    permutations of (0, +-1/phi, +-phi). Its 12 faces are perpendicular to the icosahedron's
    vertices (0, +-phi, +-1) (cyclic): each face is the 5 vertices furthest along one of
    them, ordered by angle around it. Turned about x, then y, so no edge lines up with the
    image axes."""
    v = [np.array(p, float) for p in itertools.product((-1, 1), repeat=3)]
    for a, b in itertools.product((-1 / PHI, 1 / PHI), (-PHI, PHI)):
        v += [np.array(p) for p in ((0, a, b), (a, b, 0), (b, 0, a))]
    v = np.array(v)
    faces = []
    for s, t in itertools.product((-1, 1), (-PHI, PHI)):
        for n in ((0, t, s), (t, s, 0), (s, 0, t)):
            n = np.array(n) / np.linalg.norm(n)
            d = v @ n
            ids = np.flatnonzero(d > d.max() - 1e-9)
            assert len(ids) == 5
            u = v[ids[0]] - d.max() * n
            u /= np.linalg.norm(u)
            w = np.cross(n, u)
            ang = [math.atan2((v[i] - d.max() * n) @ w, (v[i] - d.max() * n) @ u) for i in ids]
            faces.append([int(ids[k]) for k in np.argsort(ang)])
    ax, ay = (math.radians(x) for x in turn_deg)
    rx = np.array([[1, 0, 0], [0, math.cos(ax), -math.sin(ax)], [0, math.sin(ax), math.cos(ax)]])
    ry = np.array([[math.cos(ay), 0, math.sin(ay)], [0, 1, 0], [-math.sin(ay), 0, math.cos(ay)]])
    return v @ (ry @ rx).T, faces


def lua_list(rows) -> str:
    return "{\n" + ",\n".join("  {" + ", ".join(repr(float(x)) if isinstance(x, float | np.floating) else str(x)
                                               for x in r) + "}" for r in rows) + "\n}"


def obj_text(verts, faces) -> str:
    return "".join(f"v {x!r} {y!r} {z!r}\n" for x, y, z in np.asarray(verts, float).tolist()) + \
        "".join("f " + " ".join(str(i + 1) for i in f) + "\n" for f in faces)


def inline_scene(verts, faces, extra="") -> str:
    return (WHITE + f"local verts = {lua_list(verts)}\nlocal faces = {lua_list(faces)}\n"
            f"local m = gr.mesh('m', verts, faces{extra})\nm:set_material(white)\nroot:add_child(m)\n" + RENDER + "\n")


def file_scene(name) -> str:
    return WHITE + f"local m = gr.mesh('m', '{name}')\nm:set_material(white)\nroot:add_child(m)\n" + RENDER + "\n"


@pytest.fixture
def render():
    from raytracer.api import render as _render
    return _render


@pytest.fixture
def fails(load):
    def _fails(path, **kw) -> RtError:
        with pytest.raises(RtError) as e:
            load(path, **kw)
        return e.value
    return _fails


def silhouette(verts) -> np.ndarray:
    """(H, W) bool: pixel centres inside the convex hull of the vertices' pinhole
    projections (a convex solid's silhouette)."""
    t = math.tan(math.radians(FOVY) / 2)
    depth = EYE_Z - verts[:, 2]
    px = (verts[:, 0] / depth / (t * W / H) + 1) * W / 2
    py = (1 - verts[:, 1] / depth / t) * H / 2
    pts = sorted(zip(px, py))

    def half(points):
        out = []
        for p in points:
            while len(out) >= 2 and (out[-1][0] - out[-2][0]) * (p[1] - out[-2][1]) - \
                    (out[-1][1] - out[-2][1]) * (p[0] - out[-2][0]) <= 0:
                out.pop()
            out.append(p)
        return out
    hull = half(pts)[:-1] + half(pts[::-1])[:-1]   # counter-clockwise in (x, y)
    X, Y = np.meshgrid(np.arange(W) + 0.5, np.arange(H) + 0.5)
    inside = np.ones((H, W), bool)
    for (x0, y0), (x1, y1) in zip(hull, hull[1:] + hull[:1]):
        inside &= (x1 - x0) * (Y - y0) - (y1 - y0) * (X - x0) > 0
    return inside


# -- gr.mesh(name, vertices, faces) ----------------------------------------------------------
def test_inline_dodecahedron_is_the_obj_dodecahedron_and_covers_its_silhouette(write, load, render):
    verts, faces = dodecahedron()
    write("dodeca.obj", obj_text(verts, faces))
    inline, from_file = write("inline.lua", inline_scene(verts, faces)), write("file.lua", file_scene("dodeca.obj"))
    mesh = load(inline)[0].flat.mesh_groups[0].mesh
    assert (mesh.vertex_count, mesh.triangle_count) == (20, 36)   # 12 pentagons, 3 triangles each
    np.testing.assert_array_equal(mesh.positions(), verts.astype(np.float32))
    a, b = render(inline), render(from_file)
    np.testing.assert_array_equal(a, b)
    hit = a.mean(axis=2) > 0.5
    assert set(np.unique(a)) <= {0.0, 1.0}
    want = silhouette(verts)
    assert want.sum() > 300
    assert (hit != want).sum() <= 3, ((hit != want).sum(), want.sum())


def test_inline_cube_with_quads_renders_as_the_obj_cube(write, render):
    # Quads are cut into triangles as OBJ polygons are, so the images are the same bits.
    write("cube.obj", obj_text(CUBE_V, CUBE_F))
    turn = "m:rotate('x', 25) m:rotate('y', 30)\n"
    a = render(write("a.lua", inline_scene(CUBE_V, CUBE_F).replace("root:add_child(m)", turn + "root:add_child(m)")))
    b = render(write("b.lua", file_scene("cube.obj").replace("root:add_child(m)", turn + "root:add_child(m)")))
    np.testing.assert_array_equal(a, b)
    assert 0.2 < (a.mean(axis=2) > 0.5).mean() < 0.6


def test_plane_mesh_like_the_course_scenes(write, load):
    # hier.lua's plane: a quad given inline, faces 0-based, under a scaled node
    path = write("plane.lua", WHITE + """
        local plane = gr.mesh('plane', {
          { -1, 0, -1 },
          {  1, 0, -1 },
          {  1,  0, 1 },
          { -1, 0, 1  },
        }, {
          {3, 2, 1, 0}
        })
        root:add_child(plane)
        plane:set_material(white)
        plane:scale(30, 30, 30)
    """ + RENDER)
    g = load(path)[0].flat.mesh_groups[0]
    assert g.mesh.triangle_count == 2
    np.testing.assert_array_equal(g.mesh.triangles(), [[3, 2, 1], [3, 1, 0]])
    assert g.mesh.bounds == ((-1, 0, -1), (1, 0, 1))


def test_the_same_inline_mesh_made_twice_is_one_core_mesh(write, load):
    path = write("two.lua", WHITE + f"""
        for i = 1, 3 do
          local m = gr.mesh('m' .. i, {lua_list(CUBE_V)}, {lua_list(CUBE_F)})
          m:translate(3 * i, 0, 0)
          root:add_child(m)
        end
    """ + RENDER)
    groups = load(path)[0].flat.mesh_groups
    assert len(groups) == 1 and len(groups[0].materials) == 3


def test_inline_mesh_smooth_option(write, load):
    verts, faces = dodecahedron()
    path = write("s.lua", inline_scene(verts, faces, ", {smooth = true}"))
    mesh = load(path)[0].flat.mesh_groups[0].mesh
    assert mesh.has_normals and mesh.normals().shape == (20, 3)


TRI = "{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}"
BAD_MESHES = [
    (f"{TRI}, {{{{0, 1, 3}}}}", "gr.mesh: argument 3 (faces)[1][3]: a vertex index from 0 to 2 (0-based: the mesh "
                                "has 3 vertices) expected, got the number 3"),
    (f"{TRI}, {{{{0, 1, 2}}, {{2, -1, 0}}}}", "argument 3 (faces)[2][2]: a vertex index from 0 to 2"),
    (f"{TRI}, {{{{0, 1.5, 2}}}}", "argument 3 (faces)[1][2]: a whole number (a 0-based vertex index) expected, "
                                  "got the number 1.5"),
    (f"{TRI}, {{{{0, 'a', 2}}}}", "argument 3 (faces)[1][2]: a whole number (a 0-based vertex index) expected, "
                                  "got the string 'a'"),
    (f"{TRI}, {{{{0, 1}}}}", "argument 3 (faces)[1]: a list of at least 3 vertex indices expected, got a table of 2 values"),
    (f"{TRI}, {{}}", "argument 3 (faces): a list of faces (lists of 0-based vertex indices) expected, got an empty table"),
    (f"{TRI}, nil", "argument 3 (faces): a list of faces (lists of 0-based vertex indices) expected, got nil"),
    ("{}, {{0, 1, 2}}", "argument 2 (vertices): a list of {x, y, z} expected, got an empty table"),
    ("{{0, 0, 0}, {1, 0}, {0, 1, 0}}, {{0, 1, 2}}", "argument 2 (vertices)[2]: 3-tuple {x, y, z} expected, "
                                                    "got a table of 2 values"),
    ("{{0, 0, 0}, {1, 0, 'x'}, {0, 1, 0}}, {{0, 1, 2}}", "argument 2 (vertices)[2][3]: number expected, got the string 'x'"),
    ("{{0, 0, 0}, {1, 0, 1e40}, {0, 1, 0}}, {{0, 1, 2}}", "argument 2 (vertices)[2][3]: finite number within "
                                                          "single-precision range expected, got the number 1e+40"),
    ("{{0, 0, 0}, {1, 0, 0/0}, {0, 1, 0}}, {{0, 1, 2}}", "argument 2 (vertices)[2][3]: finite number"),
    ("{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, up = 1}, {{0, 1, 2}}", "argument 2 (vertices): a list of {x, y, z} expected, "
                                                               "got a table with the key 'up'"),
    (f"{TRI}, {{{{0, 1, 2}}}}, {{smooth = 1}}", "gr.mesh: options.smooth: true or false expected, got the number 1"),
    (f"{TRI}, {{{{0, 1, 2}}}}, {{smoth = true}}", "unknown field 'smoth'"),
]


@pytest.mark.parametrize("args,message", BAD_MESHES)
def test_bad_inline_mesh_is_one_located_line(write, fails, args, message):
    path = write("bad.lua", "local root = gr.node('root')\n\nlocal m = gr.mesh('m', " + args + ")\n" + RENDER)
    e = fails(path)
    assert e.line == 3 and str(e.path).endswith("bad.lua")
    assert message in e.message and "\n" not in e.message


def test_inline_mesh_error_is_fatal_under_pcall(write, fails):
    e = fails(write("p.lua", "local root = gr.node('root')\npcall(gr.mesh, 'm', {{0, 0, 0}}, {{0, 0, 1}})\n" + RENDER))
    assert e.line == 2 and "a vertex index from 0 to 0" in e.message


# -- io.open, io.lines, string.gfind: a readobj-style helper ---------------------------------
READOBJ = """
    -- readobj(name): the vertices and 0-based faces of an OBJ file, as the course helper reads them
    function readobj(fname)
      local f = io.open(fname, 'r')
      if not f then error('cannot open ' .. fname) end
      local verts, faces = {}, {}
      for line in f:lines() do
        if string.sub(line, 1, 2) == 'v ' then
          local v = {}
          for x in string.gfind(line, '%S+') do
            if x ~= 'v' then table.insert(v, tonumber(x)) end
          end
          table.insert(verts, v)
        elseif string.sub(line, 1, 2) == 'f ' then
          local face = {}
          for i in string.gfind(line, '(%d+)') do table.insert(face, tonumber(i) - 1) end
          table.insert(faces, face)
        end
      end
      f:close()
      return verts, faces
    end
"""


def readobj_scene(name) -> str:
    return "dofile('readobj.lua')\n" + WHITE + f"""local m = gr.mesh('m', readobj('{name}'))
m:set_material(white)
m:rotate('x', 25) m:rotate('y', 30)
root:add_child(m)
""" + RENDER + "\n"


def test_readobj_helper_gives_the_image_of_the_obj_file(write, load, render):
    write("readobj.lua", READOBJ)
    write("meshes/cube.obj", "# a cube\n" + obj_text(CUBE_V, CUBE_F))
    a = render(write("a.lua", readobj_scene("meshes/cube.obj")))
    b = render(write("b.lua", file_scene("meshes/cube.obj").replace("root:add_child(m)",
                                                                    "m:rotate('x', 25) m:rotate('y', 30)\nroot:add_child(m)")))
    np.testing.assert_array_equal(a, b)
    # rt batch hashes what a scene read: the OBJ read through io.open is among its files
    assert any(str(f).endswith("cube.obj") for f in load(write("c.lua", readobj_scene("meshes/cube.obj"))).files)


def test_readobj_of_the_course_cow(write, load, shared_meshes):
    write("readobj.lua", READOBJ)
    path = write("cows.lua", readobj_scene(str(shared_meshes / "cow.obj")))
    # the cow is outside the scene's folder: it is read from the asset search path
    mine = load(path, asset_path=[str(shared_meshes)])[0].flat.mesh_groups[0].mesh
    from raytracer import _core
    theirs = _core.Mesh.load(str(shared_meshes / "cow.obj"))
    np.testing.assert_array_equal(mine.positions(), theirs.positions())
    np.testing.assert_array_equal(mine.triangles(), theirs.triangles())
    assert mine.triangle_count == 5804


def test_read_formats_and_io_lines(write, load, capsys):
    write("data/numbers.txt", "1 2.5 -3e2\nsecond line\r\nlast")
    path = write("r.lua", """
        local f = io.open('data/numbers.txt')
        print(f:read('n', '*n', 'n'))
        print(f:read('*l'))           -- the rest of the first line (empty)
        print(f:read('L'))            -- keeps its end of line
        print(f:read(2), f:read(0))
        print(f:read('a'))
        print(f:read('a'), f:read('l'), f:read(1), f:read(0))
        print(f:close(), tostring(f))
        print(pcall(f.read, f))
        local n = 0
        for a, b in io.lines('data/numbers.txt', 1, 'l') do n = n + 1; print(a, b) end
        for l in io.open('data/numbers.txt', 'rb'):lines() do print('[' .. l .. ']') end
        print(io.open('data/none.txt'))
        print(('a bb ccc'):gfind('%a+')())
    """ + "local root = gr.node('root')\n" + RENDER)
    load(path)
    # print shows a carriage return as \r (rt escapes control characters in what it prints)
    out = capsys.readouterr().err.split("\n")
    assert out[:6] == ["1\t2.5\t-300.0", "", "second line\\r", "", "la\t", "st"]
    assert out[6:8] == ["\tnil\tnil\tnil", "true\tfile (closed)"]
    assert out[8].startswith("false\t") and "attempt to use a closed file" in out[8]
    assert out[9:12] == ["1\t 2.5 -3e2", "s\tecond line\\r", "l\tast"]
    assert out[12:15] == ["[1 2.5 -3e2]", "[second line\\r]", "[last]"]
    assert out[15].startswith("nil\tdata/none.txt: No such file") and out[15].endswith("\t2")
    assert out[16] == "a"


def test_io_lines_of_a_missing_file_fails_at_its_line(write, fails):
    e = fails(write("m.lua", "local root = gr.node('root')\nfor l in io.lines('none.txt') do end\n" + RENDER))
    assert e.line == 2 and e.message.startswith("none.txt: No such file")


def test_files_on_the_asset_search_path_can_be_read(tmp_path, write, load, fails):
    assets = tmp_path / "assets"
    assets.mkdir()
    (assets / "note.txt").write_text("from the asset path\n")
    path = write("scn/a.lua", "assert(assert(io.open('note.txt')):read('l') == 'from the asset path')\n"
                 "local root = gr.node('root')\n" + RENDER)
    assert load(path, asset_path=[str(assets)])
    assert "No such file" in fails(path).message


# -- what a scene may not read or do ----------------------------------------------------------
@pytest.fixture
def secret(tmp_path):
    p = tmp_path / "secret.txt"
    p.write_text("secret\n")
    return p


@pytest.mark.parametrize("name", ["SECRET", "../secret.txt", "sub/../../secret.txt", "link.txt", "/etc/hostname",
                                  "../nothing-there.txt"])
def test_files_outside_the_scene_folders_are_refused(write, fails, secret, name):
    scn = secret.parent / "scn"
    scn.mkdir()
    (scn / "sub").mkdir()
    os.symlink(secret, scn / "link.txt")
    body = f"local ok, f = pcall(io.open, '{name.replace('SECRET', str(secret))}')\nprint(ok, f and f:read('a'))\n"
    e = fails(write("scn/s.lua", body + "local root = gr.node('root')\n" + RENDER))
    assert e.line == 1 and str(e.path).endswith("s.lua")
    assert e.message.startswith("io.open: '") and "is outside the folders this scene may read (" in e.message
    assert e.message.endswith("; allow_read=[DIR] allows it") and "\n" not in e.message


@pytest.mark.parametrize("mode", ["w", "a", "r+", "w+", "a+", "wb", "x", ""])
def test_modes_other_than_read_are_refused(write, fails, tmp_path, mode):
    write("f.txt", "x\n")
    e = fails(write("w.lua", f"local root = gr.node('root')\nlocal f = io.open('f.txt', '{mode}')\n" + RENDER))
    assert e.line == 2
    assert e.message == f"io.open: argument 2 (mode): 'r' or 'rb' expected (scene scripts can only read files), got '{mode}'"
    assert (tmp_path / "f.txt").read_text() == "x\n"


@pytest.mark.parametrize("expr", ["io.write('x')", "io.popen('ls')", "io.output('o.txt')", "io.read()", "io.tmpfile()",
                                  "io.stdout:write('x')", "io.open('f.txt'):write('x')", "io.open('f.txt'):seek('set')",
                                  "os.execute('ls')", "os.remove('f.txt')", "os.getenv('HOME')"])
def test_the_rest_of_io_and_os_is_absent(write, fails, tmp_path, expr):
    write("f.txt", "x\n")
    e = fails(write("n.lua", f"local root = gr.node('root')\n{expr}\n" + RENDER))
    assert e.line == 2 and "\n" not in e.message
    if expr.startswith("io.open"):
        assert "a file opened by io.open has no method" in e.message
    elif expr.startswith("io."):
        assert "is not available: scene scripts can only read files, with io.open and io.lines" in e.message
    assert (tmp_path / "f.txt").read_text() == "x\n"


def test_io_has_only_open_and_lines(write, load, capsys):
    load(write("k.lua", "local k = {} for n in pairs(io) do k[#k + 1] = n end table.sort(k)\n"
                        "print(table.concat(k, ' '))\nlocal root = gr.node('root')\n" + RENDER))
    assert capsys.readouterr().err.strip() == "lines open"


@pytest.mark.parametrize("name,why", [("a\\0b", "a NUL character in the name"), ("x" * 5000, "File name too long"),
                                      ("loop1", "a loop of symbolic links")])
def test_names_that_cannot_be_opened_give_nil_and_a_reason(write, load, tmp_path, capsys, name, why):
    os.symlink(tmp_path / "loop2", tmp_path / "loop1")
    os.symlink(tmp_path / "loop1", tmp_path / "loop2")
    load(write("o.lua", f"print(io.open('{name}'))\nlocal root = gr.node('root')\n" + RENDER))
    out = capsys.readouterr().err.strip()
    assert out.startswith("nil\t") and f"cannot be opened ({why})" in out and out.endswith("\t2") and len(out) < 200
