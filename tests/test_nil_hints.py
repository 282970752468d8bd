"""Issue 15, item 6: an error about a nil argument says what the scene's line shows about the
nil (a global never set, with a close name of the right kind; a local holding nil; too few
arguments; a dot where the colon belongs), and nothing more when it cannot be sure."""
from __future__ import annotations

import pytest

from raytracer.errors import RtError
from raytracer.lua.hints import closest
from raytracer.lua.luasource import call_site, tokens

SETUP = [
    "root = gr.node('root')",
    "local s1 = gr.sphere('s1')",
    "local mat = gr.material({1, 0, 0}, {0, 0, 0}, 10)",
    "local bal = gr.material({0, 0, 1}, {0, 0, 0}, 10)",
    "local ball = gr.sphere('ball')",
    "parts = {}",
]
BAD = len(SETUP) + 1
RENDER = "gr.render(root, 'x.png', 4, 4, {0, 0, 5}, {0, 0, -1}, {0, 1, 0}, 50, {0, 0, 0}, {})"
NODE_NIL = "add_child: argument 1 (child): node expected, got nil"
MAT_NIL = "set_material: argument 1 (material): material expected, got nil"

CASES = [
    # (id, bad line(s), the whole message)
    ("global, did you mean", "root:add_child(sl)",
     f"{NODE_NIL} (the global 'sl' is not defined; did you mean 's1'?)"),
    ("material undefined", "s1:set_material(mat5)",
     f"{MAT_NIL} (the global 'mat5' is not defined; did you mean 'mat'?)"),
    ("no close name", "root:add_child(zebra)", f"{NODE_NIL} (the global 'zebra' is not defined)"),
    ("a node is suggested for a node", "root:add_child(bll)",
     f"{NODE_NIL} (the global 'bll' is not defined; did you mean 'ball'?)"),
    ("a material for a material", "s1:set_material(bll)",
     f"{MAT_NIL} (the global 'bll' is not defined; did you mean 'bal'?)"),
    ("nil local", "local c; root:add_child(c)", f"{NODE_NIL} (the local 'c' is nil)"),
    ("nil parameter", "local function add(c) root:add_child(c) end add(nil)", f"{NODE_NIL} (the local 'c' is nil)"),
    ("nil upvalue", "local u; local function add() root:add_child(u) end add()", f"{NODE_NIL} (the local 'u' is nil)"),
    ("expression: index", "root:add_child(parts[3])", NODE_NIL),
    ("expression: field", "root:add_child(parts.first)", NODE_NIL),
    ("expression: call", "local function make() end root:add_child(make())", NODE_NIL),
    ("literal nil", "root:add_child(nil)", NODE_NIL),
    ("dot for colon", "root.add_child(s1)",
     f"{NODE_NIL} (to add a child to 's1', call parent:add_child(child), with a colon)"),
    ("too few arguments", "s1:scale(1, 2)",
     "scale: argument 3 (sz): number expected, got nil (the call passes only 2 arguments)"),
    ("no arguments", "gr.sphere()",
     "gr.sphere: argument 1 (name): string expected, got nil (the call passes no arguments)"),
    ("a call may give any number", "s1:scale(1, unpack({2}))", "scale: argument 3 (sz): number expected, got nil"),
    ("plain call, string", "local name = 'n'; gr.node(nme)",
     "gr.node: argument 1 (name): string expected, got nil (the global 'nme' is not defined; did you mean 'name'?)"),
    ("render root", "gr.render(roo, 'x.png', 4, 4, {0, 0, 5}, {0, 0, -1}, {0, 1, 0}, 50, {0, 0, 0}, {})",
     "gr.render: argument 1 (root): node expected, got nil (the global 'roo' is not defined; did you mean 'root'?)"),
    ("render lights", "local lights = {}; gr.render(root, 'x.png', 4, 4, {0, 0, 5}, {0, 0, -1}, {0, 1, 0}, 50, "
     "{0, 0, 0}, light)", "gr.render: argument 10 (lights): a list of lights expected, got nil (the global 'light' "
     "is not defined; did you mean 'lights'?)"),
    ("csg operand", "local u = gr.union(s1, sl)",
     "gr.union: argument 2 (operand 2): node expected, got nil (the global 'sl' is not defined; did you mean 's1'?)"),
    ("case slip", "root:add_child(Ball)",
     f"{NODE_NIL} (the global 'Ball' is not defined; did you mean 'ball'?)"),
    # Not sure which call or which frame: just "got nil".
    ("two calls on the line", "root:add_child(s1) root:add_child(sl)", NODE_NIL),
    ("through pcall", "local ok, e = pcall(root.add_child, root, sl) error(e, 0)", NODE_NIL),
    ("gr function renamed", "local node = gr.node; node(nme)", "gr.node: argument 1 (name): string expected, got nil"),
    ("another gr-like table", "local g = gr; g.node(nme)", "gr.node: argument 1 (name): string expected, got nil"),
    ("load()ed chunk", "load('root:add_child(sl)')()", NODE_NIL),
    ("in a comment and a string", "local t = ' root:add_child(s1) ' -- root:add_child(s1)\nroot:add_child(sl)",
     f"{NODE_NIL} (the global 'sl' is not defined; did you mean 's1'?)"),
]


def script(bad: str) -> str:
    return "\n".join(SETUP + [bad, RENDER]) + "\n"


@pytest.mark.parametrize("bad,message", [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_nil_argument_message(write, load, bad, message):
    path = write("scene.lua", script(bad))
    with pytest.raises(RtError) as e:
        load(path)
    line = BAD + bad.count("\n")
    assert str(e.value) == f"{path}:{line}: {message}"


def test_multi_line_call(write, load):
    """Lua 5.4 reports a call at the line its arguments open on."""
    path = write("scene.lua", script("root\n  :add_child(\n  sl)"))
    with pytest.raises(RtError) as e:
        load(path)
    assert str(e.value) == f"{path}:{BAD + 1}: {NODE_NIL} (the global 'sl' is not defined; did you mean 's1'?)"


def test_tail_call_is_not_looked_into(write, load):
    path = write("scene.lua", script("local function f() return root:add_child(sl) end f()"))
    with pytest.raises(RtError) as e:
        load(path)
    assert e.value.message.startswith(NODE_NIL + " (the add_child call is a tail call")
    assert "'sl'" not in e.value.message


def test_hint_in_a_required_file(write, load):
    write("lib.lua", "local M = {}\nfunction M.add(parent)\n  parent:add_child(chld)\nend\nreturn M\n")
    path = write("scene.lua", "local lib = require('lib')\nchild = gr.sphere('c')\nroot = gr.node('root')\n"
                              f"lib.add(root)\n{RENDER}\n")
    with pytest.raises(RtError) as e:
        load(path)
    assert str(e.value) == (f"{path.parent / 'lib.lua'}:3: {NODE_NIL} (the global 'chld' is not defined; "
                            "did you mean 'child'?)")


def test_call_site_reading():
    toks = tokens("a:add_child(x, {1, f(2)}, 'y')\n--[[ b:add_child(z) ]] c.add_child(\n[[s]])\n")
    site = call_site(toks, 1, "add_child", True)
    assert site.style == "colon" and [[t.text for t in a] for a in site.args][0] == ["x"]
    assert len(site.args) == 3 and site.last_is_single()
    dot = call_site(toks, 2, "add_child", True)
    assert dot.style == "dot" and dot.args[0][0].kind == "string"
    assert call_site(toks, 3, "add_child", True) is None
    assert tokens("x = 'unterminated") is None


@pytest.mark.parametrize("name,candidates,expected", [
    ("sl", ["s1", "root"], "s1"),          # a look-alike, the case
    ("mat5", ["mat", "root"], "mat"),
    ("x", ["y", "z"], None),               # one letter: no guess
    ("sphree", ["sphere", "root"], "sphere"),
    ("zebra", ["root", "s1"], None),
    ("Ball", ["ball", "bal"], "ball"),
])
def test_closest(name, candidates, expected):
    assert closest(name, candidates) == expected
