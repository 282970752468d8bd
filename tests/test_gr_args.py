"""Argument checking of the gr API: every mistake is a RtError naming the scene file and
the line of the call that made it (`path:line: message`), in the classic wording where
there is one ("3-tuple expected", "Axis must be x, y or z", "Geometry node expected")."""
from __future__ import annotations

import time

import pytest

from raytracer.errors import RtError

SETUP = [
    "-- a scene with a mistake in it",
    "local root = gr.node('root')",
    "local s = gr.sphere('s')",
    "local plain = gr.node('plain')",
    "local mat = gr.material({1, 0, 0}, {0, 0, 0}, 10)",
    "local l = gr.light({0, 5, 0}, {1, 1, 1}, {1, 0, 0})",
    "root:add_child(s)",
    "",
]
BAD_LINE = len(SETUP) + 1
RENDER = "gr.render(root, 'x.png', 4, 4, {0, 0, 0}, {0, 0, -1}, {0, 1, 0}, 50, {0, 0, 0}, {l})"

CASES = [
    # (id, bad line, fragments the message must contain)
    ("tuple 2 for 3", "gr.nh_sphere('n', {1, 2}, 1)", ["3-tuple expected"]),
    ("tuple 4 for 3", "gr.nh_box('n', {1, 2, 3, 4}, 1)", ["3-tuple expected"]),
    ("kd too short", "gr.material({1, 1}, {0, 0, 0}, 10)", ["3-tuple expected"]),
    ("falloff too long", "gr.light({0, 0, 0}, {1, 1, 1}, {1, 0, 0, 0})", ["3-tuple expected"]),
    ("joint range", "gr.joint('j', {0, 1}, {0, 0, 0})", ["3-tuple expected"]),
    ("eye too short", "gr.render(root, 'x.png', 4, 4, {0, 0}, {0, 0, -1}, {0, 1, 0}, 50, {0, 0, 0}, {l})",
     ["3-tuple expected"]),
    ("number for tuple", "gr.light(5, {1, 1, 1}, {1, 0, 0})", ["3-tuple expected"]),
    ("bad axis", "s:rotate('w', 10)", ["Axis must be x, y or z"]),
    ("two-letter axis", "s:rotate('xy', 10)", ["Axis must be x, y or z"]),
    ("empty axis", "s:rotate('', 10)", ["Axis must be x, y or z"]),
    ("material on plain node", "plain:set_material(mat)", ["Geometry node expected"]),
    ("material on joint", "gr.joint('j', {0, 0, 0}, {0, 0, 0}):set_material(mat)", ["Geometry node expected"]),
    ("nan translate", "s:translate(0/0, 0, 0)", ["finite"]),
    ("inf scale", "s:scale(1, 1/0, 1)", ["finite"]),
    ("-inf rotate", "s:rotate('x', -1/0)", ["finite"]),
    ("nan in tuple", "gr.nh_sphere('n', {0, 0/0, 0}, 1)", ["finite"]),
    ("inf radius", "gr.nh_sphere('n', {0, 0, 0}, 1/0)", ["finite"]),
    ("nan shininess", "gr.material({1, 1, 1}, {0, 0, 0}, 0/0)", ["finite"]),
    ("inf light colour", "gr.light({0, 0, 0}, {1, 1/0, 1}, {1, 0, 0})", ["finite"]),
    ("string for number", "s:translate('a', 0, 0)", ["number expected"]),
    ("missing number", "s:scale(1, 2)", ["number expected"]),
    ("boolean for number", "s:rotate('x', true)", ["number expected"]),
    ("number for name", "gr.sphere(3)", ["string expected"]),
    ("table for name", "gr.node({})", ["string expected"]),
    ("number for axis", "s:rotate(1, 10)", []),
    ("add_child of a number", "root:add_child(5)", []),
    ("add_child of a material", "root:add_child(mat)", []),
    ("set_material of a light", "s:set_material(l)", []),
    ("set_material of a table", "s:set_material({1, 0, 0})", []),
    ("forged node", "root:add_child({})", []),
    ("negative radius", "gr.nh_sphere('n', {0, 0, 0}, -1)", []),
    ("zero-size box", "gr.nh_box('n', {0, 0, 0}, 0)", []),
    ("dot for colon: translate", "s.translate(1, 2, 3)", ["colon"]),
    ("dot for colon: rotate", "s.rotate('x', 10)", ["colon"]),
    # root.add_child(s) is s:add_child(nil): the line shows the dot (tests/test_nil_hints.py)
    ("dot for colon: add_child", "root.add_child(s)", ["colon"]),
    ("dot for colon: set_material", "s.set_material(mat)", ["colon"]),
    ("misspelt gr function", "gr.sphree('x')", ["sphere"]),
    ("misspelt nh_box", "gr.nh_bx('x', {0, 0, 0}, 1)", ["nh_box"]),
    ("misspelt method", "s:tranlsate(1, 2, 3)", ["translate"]),
    ("root not a node", "gr.render(mat, 'x.png', 4, 4, {0, 0, 0}, {0, 0, -1}, {0, 1, 0}, 50, {0, 0, 0}, {l})",
     []),
    ("light list holds a sphere",
     "gr.render(root, 'x.png', 4, 4, {0, 0, 0}, {0, 0, -1}, {0, 1, 0}, 50, {0, 0, 0}, {s})", []),
    ("lights a number",
     "gr.render(root, 'x.png', 4, 4, {0, 0, 0}, {0, 0, -1}, {0, 1, 0}, 50, {0, 0, 0}, 3)", []),
    ("missing lights", "gr.render(root, 'x.png', 4, 4, {0, 0, 0}, {0, 0, -1}, {0, 1, 0}, 50, {0, 0, 0})", []),
    ("width not a number",
     "gr.render(root, 'x.png', 'big', 4, {0, 0, 0}, {0, 0, -1}, {0, 1, 0}, 50, {0, 0, 0}, {l})", []),
    ("zero height", "gr.render(root, 'x.png', 4, 0, {0, 0, 0}, {0, 0, -1}, {0, 1, 0}, 50, {0, 0, 0}, {l})", []),
    ("fractional width",
     "gr.render(root, 'x.png', 4.5, 4, {0, 0, 0}, {0, 0, -1}, {0, 1, 0}, 50, {0, 0, 0}, {l})", []),
    ("fovy 180", "gr.render(root, 'x.png', 4, 4, {0, 0, 0}, {0, 0, -1}, {0, 1, 0}, 180, {0, 0, 0}, {l})", []),
    ("zero view", "gr.render(root, 'x.png', 4, 4, {0, 0, 0}, {0, 0, 0}, {0, 1, 0}, 50, {0, 0, 0}, {l})", []),
    ("up parallel to view",
     "gr.render(root, 'x.png', 4, 4, {0, 0, 0}, {0, 2, 0}, {0, 1, 0}, 50, {0, 0, 0}, {l})", []),
    ("output not an image",
     "gr.render(root, 'x.txt', 4, 4, {0, 0, 0}, {0, 0, -1}, {0, 1, 0}, 50, {0, 0, 0}, {l})", []),
    ("call a nil global", "frobnicate(1)", []),
    ("index a nil", "local t = nil; t.x = 1", []),
    ("error()", "error('my own message')", ["my own message"]),
    ("error with a table", "error({code = 1})", []),
    ("error level 0", "error('no position', 0)", ["no position"]),
]


def script(bad: str) -> str:
    return "\n".join(SETUP + [bad, RENDER]) + "\n"


def expect_error(path, load, line, fragments=()):
    with pytest.raises(RtError) as e:
        load(path)
    err = e.value
    assert err.path == str(path), f"error names {err.path!r}, not the scene: {err}"
    assert err.line == line, f"error at line {err.line}, expected {line}: {err}"
    assert str(err) == f"{path}:{line}: {err.message}"
    assert "\n" not in str(err)
    for f in fragments:
        assert f in err.message, err.message
    return err


@pytest.mark.parametrize("bad,fragments", [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_bad_call_names_file_and_line(write, load, bad, fragments):
    path = write("scene.lua", script(bad))
    expect_error(path, load, BAD_LINE, fragments)


def test_good_script_loads(write, load):
    """The setup above is fine on its own: the failures are the bad lines."""
    jobs = load(write("good.lua", script("s:rotate('X', 10)")))
    assert len(jobs) == 1 and jobs[0].output == "x.png"


def test_syntax_error_names_its_line(write, load):
    path = write("syntax.lua", "local a = 1\nlocal b = 2\nlocal c = = 3\n" + RENDER + "\n")
    expect_error(path, load, 3)


def test_error_inside_a_function_names_the_call_inside(write, load):
    path = write("fn.lua", """\
        local function make(name)
          local n = gr.sphere(name)
          n:rotate('q', 1)
          return n
        end
        make('a')
    """)
    expect_error(path, load, 3, ["Axis must be x, y or z"])


def test_single_light_instead_of_a_list(write, load):
    path = write("scene.lua", script(
        "gr.render(root, 'x.png', 4, 4, {0, 0, 0}, {0, 0, -1}, {0, 1, 0}, 50, {0, 0, 0}, l)"))
    expect_error(path, load, BAD_LINE, [])


def test_error_in_a_required_file_names_that_file(write, load):
    lib = write("lib.lua", "local M = {}\nfunction M.bad()\n  local n = gr.nh_sphere('x', {0, 0}, 1)\n"
                           "  return n\nend\nreturn M\n")
    path = write("main.lua", "local lib = require('lib')\nlib.bad()\n")
    with pytest.raises(RtError) as e:
        load(path)
    assert e.value.path == str(lib) and e.value.line == 3
    assert str(e.value).startswith(f"{lib}:3: ")
    assert "3-tuple expected" in e.value.message


def test_error_in_a_tail_call_names_the_calling_line_and_says_why(write, load):
    # Lua drops the frame of a function that ends in `return f(...)` before f runs, so the
    # nearest line that still exists is the call of `ball` (line 5); the message says so.
    path = write("tail.lua", """\
        local function ball(name)
          return gr.sphere(name)
        end
        local root = gr.node('root')
        root:add_child(ball(42))
        gr.render(root, 'x.png', 4, 4, {0, 0, 0}, {0, 0, -1}, {0, 1, 0}, 50, {0, 0, 0}, {})
    """)
    expect_error(path, load, 5, ["string expected", "tail call"])


# -- cycles --------------------------------------------------------------------------------
def test_cycle_is_named_at_the_add_child_that_closed_it(write, load):
    path = write("cycle.lua", """\
        local a = gr.node('a')
        local b = gr.node('b')
        local c = gr.node('c')
        a:add_child(b)
        b:add_child(c)
        c:add_child(gr.sphere('s'))
        c:add_child(a)
        gr.render(a, 'x.png', 4, 4, {0, 0, 0}, {0, 0, -1}, {0, 1, 0}, 50, {0, 0, 0}, {})
    """)
    err = expect_error(path, load, 7)
    assert "cycle" in err.message


def test_self_cycle(write, load):
    path = write("self.lua", """\
        local a = gr.node('a')

        a:add_child(a)
        gr.render(a, 'x.png', 4, 4, {0, 0, 0}, {0, 0, -1}, {0, 1, 0}, 50, {0, 0, 0}, {})
    """)
    assert "cycle" in expect_error(path, load, 3).message


def test_diamond_is_not_a_cycle(write, load):
    jobs = load(write("diamond.lua", """\
        local top = gr.node('top')
        local l, r = gr.node('l'), gr.node('r')
        local s = gr.sphere('s')
        top:add_child(l); top:add_child(r)
        l:add_child(s); r:add_child(s)
        gr.render(top, 'x.png', 4, 4, {0, 0, 0}, {0, 0, -1}, {0, 1, 0}, 50, {0, 0, 0}, {})
    """))
    assert len(jobs[0].flat.shape_kinds) == 2


# -- meshes --------------------------------------------------------------------------------
def test_missing_obj_is_named_at_the_gr_mesh_line(write, load):
    path = write("m.lua", """\
        local root = gr.node('root')

        local cow = gr.mesh('cow', 'no_such_cow.obj')
        root:add_child(cow)
        gr.render(root, 'x.png', 4, 4, {0, 0, 0}, {0, 0, -1}, {0, 1, 0}, 50, {0, 0, 0}, {})
    """)
    assert "no_such_cow.obj" in expect_error(path, load, 3).message


def test_malformed_obj_is_named_at_the_obj_line(write, load):
    obj = write("bad.obj", "# a broken mesh\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 5\n")
    path = write("m.lua", """\
        local root = gr.node('root')
        root:add_child(gr.mesh('b', 'bad.obj'))
        gr.render(root, 'x.png', 4, 4, {0, 0, 0}, {0, 0, -1}, {0, 1, 0}, 50, {0, 0, 0}, {})
    """)
    with pytest.raises(RtError) as e:
        load(path)
    err = e.value
    assert err.path is not None and err.path.endswith("bad.obj")
    assert err.line == 6
    assert str(err).startswith(f"{err.path}:6: ")
    # the message also says which gr.mesh call loaded it
    assert "m.lua" in err.message
    assert obj.exists()


def test_obj_next_to_the_scene_is_found_from_another_cwd(write, load, tmp_path, monkeypatch):
    write("scenes/tri.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    path = write("scenes/m.lua", """\
        local root = gr.node('root')
        root:add_child(gr.mesh('t', 'tri.obj'))
        gr.render(root, 'x.png', 4, 4, {0, 0, 0}, {0, 0, -1}, {0, 1, 0}, 50, {0, 0, 0}, {})
    """)
    (tmp_path / "elsewhere").mkdir()
    monkeypatch.chdir(tmp_path / "elsewhere")
    jobs = load(path)
    assert jobs[0].flat.mesh_groups[0].mesh.triangle_count == 1


def test_obj_lookup_order(write, load, tmp_path, monkeypatch):
    """Next to the scene first, then the current directory, then the asset search path."""
    one = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"
    two = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n"
    three = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 2 0\nf 1 2 3 4 5\n"
    write("scenes/near.obj", one)
    write("cwd/near.obj", two)
    write("cwd/here.obj", two)
    write("assets/here.obj", three)
    write("assets/far.obj", three)
    write("env/env.obj", one)
    path = write("scenes/m.lua", """\
        local root = gr.node('root')
        root:add_child(gr.mesh('a', 'near.obj'))
        root:add_child(gr.mesh('b', 'here.obj'))
        root:add_child(gr.mesh('c', 'far.obj'))
        root:add_child(gr.mesh('d', 'env.obj'))
        gr.render(root, 'x.png', 4, 4, {0, 0, 0}, {0, 0, -1}, {0, 1, 0}, 50, {0, 0, 0}, {})
    """)
    monkeypatch.chdir(tmp_path / "cwd")
    monkeypatch.setenv("RT_ASSET_PATH", str(tmp_path / "env"))
    jobs = load(path, asset_path=[str(tmp_path / "assets")])
    counts = sorted(g.mesh.triangle_count for g in jobs[0].flat.mesh_groups)
    # near.obj from the scene's folder (1), here.obj from the cwd (2), far.obj from the
    # asset path (3), env.obj from $RT_ASSET_PATH (1)
    assert counts == [1, 1, 2, 3]
    by_name = {g.mesh.path.replace("\\", "/").split("/")[-2]: g.mesh.triangle_count for g in jobs[0].flat.mesh_groups
               if g.mesh.path.endswith("near.obj")}
    assert by_name == {"scenes": 1}


# -- whole-script problems -----------------------------------------------------------------
def test_script_that_never_renders(write, load):
    path = write("norender.lua", "local root = gr.node('root')\nroot:add_child(gr.sphere('s'))\n")
    with pytest.raises(RtError) as e:
        load(path)
    assert e.value.path == str(path)
    assert "gr.render" in e.value.message
    assert str(e.value).startswith(f"{path}:")


def test_pcall_does_not_swallow_a_gr_error(write, load):
    path = write("pcall.lua", """\
        local root = gr.node('root')
        local ok, err = pcall(function()
          root:rotate('sideways', 10)
        end)
        assert(not ok)
        gr.render(root, 'x.png', 4, 4, {0, 0, 0}, {0, 0, -1}, {0, 1, 0}, 50, {0, 0, 0}, {})
    """)
    expect_error(path, load, 3, ["Axis must be x, y or z"])


def test_gr_error_through_pcall_directly_names_the_scene(write, load):
    path = write("pcall2.lua", "local root = gr.node('root')\nlocal ok = pcall(gr.sphere, 3)\n"
                 "gr.render(root, 'x.png', 4, 4, {0, 0, 0}, {0, 0, -1}, {0, 1, 0}, 50, {0, 0, 0}, {})\n")
    expect_error(path, load, 2, ["string expected"])


def test_huge_image_is_refused_before_allocating(write):
    from raytracer.api import render

    path = write("huge.lua", """\
        local root = gr.node('root')
        root:add_child(gr.sphere('s'))

        gr.render(root, 'huge.png', 1000000, 1000000, {0, 0, 5}, {0, 0, -1}, {0, 1, 0}, 50, {0, 0, 0}, {})
    """)
    t0 = time.perf_counter()
    with pytest.raises(RtError) as e:
        render(path)
    assert time.perf_counter() - t0 < 10
    assert (e.value.path, e.value.line) == (str(path), 4)
    assert "1000000x1000000" in e.value.message


def test_huge_size_override_is_refused(write):
    from raytracer.api import render

    path = write("small.lua", """\
        local root = gr.node('root')
        gr.render(root, 'small.png', 4, 4, {0, 0, 5}, {0, 0, -1}, {0, 1, 0}, 50, {0, 0, 0}, {})
    """)
    with pytest.raises(RtError) as e:
        render(path, width=3_000_000, height=2_000_000)
    assert (e.value.path, e.value.line) == (str(path), 2)
