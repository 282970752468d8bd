"""The script's DAG (lua/dag.lua, its store and walk in C++: ext/bindings/lua_store.cpp,
lua_walk.cpp; issue 13 part 1): the common gr calls never cross into Python, the matrices
come from one fixed arithmetic (the same bits whether Lua, C++ or numpy composes them, on
any machine), and bulk data crosses whole."""
from __future__ import annotations

import math

import numpy as np
import pytest

import raytracer.lua.runtime as runtime
from raytracer.lua.dagview import binary
from raytracer.scene.transforms import mul

RENDER = "gr.render(root, 'x.png', 4, 4, {0, 0, 10}, {0, 0, -1}, {0, 1, 0}, 50, {0, 0, 0}, {})\n"


def rotation12(axis: str, degrees: float) -> np.ndarray:
    """lua/dag.lua's rotation, written independently: right-handed, degrees."""
    a = math.radians(degrees)
    c, s = math.cos(a), math.sin(a)
    m = np.eye(4)
    i, j = {"x": (1, 2), "y": (2, 0), "z": (0, 1)}[axis]
    m[i, i], m[i, j], m[j, i], m[j, j] = c, -s, s, c
    return m[:3].reshape(1, 12)


def translation12(x, y, z) -> np.ndarray:
    m = np.eye(4)
    m[:3, 3] = (x, y, z)
    return m[:3].reshape(1, 12)


def scaling12(x, y, z) -> np.ndarray:
    return np.diag((x, y, z, 1.0))[:3].reshape(1, 12)


def test_common_calls_never_cross_into_python(write, load, monkeypatch):
    """10^4 boxes (three gr calls each) and transforms: a handful of bridge calls, not one
    a node (the material, the light, the render)."""
    calls = []
    wrap = runtime.ScriptRun._wrap

    def counting(self, fn):
        inner = wrap(self, fn)
        return lambda *a: (calls.append(1), inner(*a))[1]
    monkeypatch.setattr(runtime.ScriptRun, "_wrap", counting)
    path = write("boxes.lua", "local m = gr.material({1, 0, 0}, {0, 0, 0}, 1)\nroot = gr.node('root')\n"
                 "for i = 1, 10000 do\n  local b = gr.nh_box('b' .. i, {i, 0, 0}, 1)\n  b:set_material(m)\n"
                 "  b:rotate('Y', 10); b:scale(1, 2, 1); b:translate(0, 1, 0)\n  root:add_child(b)\nend\n" + RENDER)
    jobs = load(path)
    assert len(jobs[0].flat.shape_kinds) == 10000
    assert len(calls) < 5, len(calls)


def test_world_matrices_are_the_fixed_arithmetic_bit_for_bit(write, load):
    """A chain of transforms on a parent and its child, composed in Lua (the node blocks,
    the path matrices) and in numpy (the instances): the same bits as transforms.mul in the
    same order, and the classic product within rounding."""
    path = write("chain.lua", "root = gr.node('root')\nlocal a = gr.node('a')\n"
                 "a:rotate('x', 33.3); a:translate(1.25, -2, 0.1); a:scale(0.7, 1.3, 2.1); a:rotate('z', -71)\n"
                 "local s = gr.nh_sphere('s', {0.3, -0.2, 1.7}, 0.9)\ns:rotate('y', 12.5); s:translate(0.5, 0.25, -3)\n"
                 "a:add_child(s)\nroot:add_child(a)\n" + RENDER)
    got = load(path)[0].flat.shape_matrices.reshape(-1, 12)
    ident = np.eye(4)[:3].reshape(1, 12)
    a = ident
    for t in (rotation12("x", 33.3), translation12(1.25, -2, 0.1), scaling12(0.7, 1.3, 2.1), rotation12("z", -71)):
        a = mul(t, a)
    s = ident
    for t in (rotation12("y", 12.5), translation12(0.5, 0.25, -3)):
        s = mul(t, s)
    place = np.array([[0.9, 0, 0, 0.3, 0, 0.9, 0, -0.2, 0, 0, 0.9, 1.7]])
    expected = mul(a, mul(s, place))
    assert got.tobytes() == expected.tobytes()
    classic = a.reshape(3, 4)
    full = np.vstack([classic, [0, 0, 0, 1]]) @ np.vstack([s.reshape(3, 4), [0, 0, 0, 1]]) \
        @ np.vstack([place.reshape(3, 4), [0, 0, 0, 1]])
    np.testing.assert_allclose(got.reshape(3, 4), full[:3], rtol=1e-14, atol=1e-14)


def test_instances_of_a_subtree_under_two_parents(write, load):
    path = write("inst.lua", "root = gr.node('root')\nlocal arm = gr.node('arm')\n"
                 "arm:add_child(gr.sphere('ball'))\narm:add_child(gr.cube('box'))\n"
                 "for k = 1, 3 do\n  local p = gr.node('p' .. k)\n  p:translate(k, 0, 0)\n  p:add_child(arm)\n"
                 "  root:add_child(p)\nend\n" + RENDER)
    flat = load(path)[0].flat
    assert len(flat.shape_kinds) == 6
    assert sorted(flat.shape_matrices[:, 0, 3].tolist()) == [1, 1, 2, 2, 3, 3]


def test_packed_bytes_cross_whole(write, load):
    """Packed numbers whose bytes look like UTF-8 text (or are not UTF-8) arrive unchanged:
    matrices with every byte value, through the bridge's codec."""
    values = [float.fromhex("0x1.c3a9e282acp+3"), -0.0, 1e-310, float.fromhex("0x1.ffffffffffffp+1023"), 0.1]
    body = "root = gr.node('root')\n" + "".join(
        f"do local b = gr.cube('c{i}'); b:translate({v!r}, 0, 0); root:add_child(b) end\n"
        for i, v in enumerate(values))
    flat = load(write("bytes.lua", body + RENDER))[0].flat
    got = sorted(flat.shape_matrices[:, 0, 3].tolist(), key=lambda x: (math.copysign(1, x), abs(x)))
    want = sorted([v + 0.0 * 0 for v in values], key=lambda x: (math.copysign(1, x), abs(x)))
    assert [x.hex() for x in got] == [x.hex() for x in want]
    assert binary("\xff" + "\x00\x00\x80\x3f", np.float32).tolist() == [1.0]   # packed strings (gr.implicit)


def test_a_name_that_is_not_utf8_is_shown_not_refused(write, load):
    path = write("name.lua", "root = gr.node('root')\nlocal s = gr.sphere('caf\\233')\n"
                 "s:scale(0, 1, 1)\nroot:add_child(s)\n" + RENDER)
    with pytest.raises(Exception) as e:
        load(path)
    assert "singular transform" in str(e.value) and "caf" in str(e.value)


def test_instances_and_materials_name_their_gr_calls(write):
    """FlatScene.instance_source and material_source (rt explain) while the DAG is kept."""
    from raytracer import api
    path = write("src.lua", "root = gr.node('root')\nlocal red = gr.material({1, 0, 0}, {0, 0, 0}, 1)\n"
                 "local b = gr.nh_box('crate', {0, 0, 0}, 1)\nb:set_material(red)\nroot:add_child(b)\n"
                 "local u = gr.union('blob', gr.sphere('s1'), gr.cube('c1'))\nroot:add_child(u)\n" + RENDER)
    scene = api.load(path, keep_sources=True)
    flat = scene[0].flat
    assert flat.instance_source("shape", 0)[0::2] == ("crate", 3)
    assert flat.instance_source("csg", 0)[0::2] == ("blob", 6)
    assert flat.material_source(int(flat.shape_materials[0]))[1] == 2
    # Loaded without keep_sources, the Lua state is freed: names are unknown, not wrong.
    assert api.load(path)[0].flat.instance_source("shape", 0)[0] == "?"


def test_errors_of_python_reach_a_script_as_strings(write, load, monkeypatch):
    """Issue 14, class 4: whatever fails on the Python side of print (or of a gr call), a
    script's pcall gets a string, never a Python object it could look into."""
    from raytracer.lua.gr import GrBindings

    def failing(self, text):
        raise RuntimeError("stderr is gone")
    monkeypatch.setattr(GrBindings, "print", failing)
    path = write("p.lua", "local ok, e = pcall(print, 'hello')\n"
                 "assert(not ok and type(e) == 'string' and e:find('stderr is gone'), type(e))\n"
                 "local ok2, e2 = pcall(gr.nh_box, 'b', {0, 0}, 1)\n"
                 "assert(not ok2 and type(e2) == 'string', type(e2))\n"
                 "root = gr.node('root')\n" + RENDER)
    with pytest.raises(Exception) as err:   # the gr error stays fatal, whatever pcall did
        load(path)
    assert "3-tuple expected" in str(err.value)


def test_nodes_made_off_a_scene_files_frame_keep_the_scene_line(write):
    """A gr call through pcall (a C frame) or from a load()ed string: the store cannot take
    the caller's line itself, and the node gets the scene file's line that led to it."""
    from raytracer import api
    path = write("off.lua", "root = gr.node('root')\n"
                 "local ok, a = pcall(gr.nh_box, 'viapcall', {0, 0, 0}, 1)\n"
                 "local b = load(\"return gr.nh_sphere('viaload', {3, 0, 0}, 1)\")()\n"
                 "local c = gr.cube('plain')\n"
                 "pcall(root.add_child, root, a)\nroot:add_child(b)\nroot:add_child(c)\n" + RENDER)
    flat = api.load(path, keep_sources=True)[0].flat
    got = sorted(flat.instance_source("shape", i)[0::2] for i in range(3))
    assert got == [("plain", 4), ("viaload", 3), ("viapcall", 2)]


def test_a_node_handle_cannot_be_forged_or_opened(write, load):
    """Handles are userdata with the locked node metatable: a table dressed up as a node is
    refused with the usual message, and a handle shows no id or fields."""
    path = write("forge.lua", "root = gr.node('root')\n"
                 "assert(getmetatable(root) == 'node' and not pcall(setmetatable, root, {}))\n"
                 "assert(tostring(root):match('^node #%d+$'))\n"
                 "local fake = setmetatable({}, {__metatable = 'node'})\n"
                 "root:add_child(fake)\n" + RENDER)
    with pytest.raises(Exception) as e:
        load(path)
    assert "forge.lua:5: add_child: argument 1 (child)" in str(e.value), str(e.value)


def test_the_walk_reports_a_cycle_and_the_instance_guard(write, load, monkeypatch):
    """The store's walk: a cycle at the add_child that closed it; too many paths refused
    before anything is allocated (the guard, lowered here)."""
    from raytracer.scene import flatten
    cyc = write("cyc.lua", "root = gr.node('root')\nlocal a = gr.node('a')\nlocal b = gr.node('b')\n"
                "root:add_child(a)\na:add_child(b)\nb:add_child(a)\n" + RENDER)
    with pytest.raises(Exception) as e:
        load(cyc)
    assert "cyc.lua:6: add_child makes a cycle: node 'a' is its own ancestor (a -> b -> a)" in str(e.value)
    monkeypatch.setattr(flatten, "MAX_INSTANCES", 99)
    many = write("many.lua", "root = gr.node('root')\nlocal l = gr.node('l')\nl:add_child(gr.sphere('s'))\n"
                 "for k = 1, 10 do local m = gr.node('m' .. k)\n  for j = 1, 10 do m:add_child(l) end\n"
                 "  root:add_child(m)\nend\n" + RENDER)
    with pytest.raises(Exception) as e:
        load(many)
    assert "more than 99 instances" in str(e.value)
    monkeypatch.setattr(flatten, "MAX_INSTANCES", 100)
    assert len(load(many)[0].flat.shape_kinds) == 100


@pytest.mark.parametrize("chunk", [3, 1 << 16])
def test_the_store_composes_the_bits_numpy_does(write, load, monkeypatch, chunk):
    """scene/flatten.py's world matrices, composed by the store (C++) and by numpy: the same
    bytes, at shutter open and close, chunk by chunk (a chunk with an nh primitive
    multiplies every leaf by its placement, which can turn a -0.0 into 0.0)."""
    from raytracer.scene import flatten
    body = ("root = gr.node('root')\nlocal g = gr.node('g')\ng:rotate('y', 180); g:scale(-1, 1, 1)\n"
            "root:add_child(g)\nlocal mv = gr.node('mv')\nmv:translate(0.5, 0, -0.0)\n"
            "mv:motion({translate = {1, 2, 3}, rotate = {'z', 30}})\nroot:add_child(mv)\n"
            "for i = 1, 7 do\n  local c = gr.cube('c' .. i); c:rotate('x', 90 * i); c:translate(-0.0, i, 0)\n"
            "  g:add_child(c)\n  if i % 3 == 0 then local b = gr.nh_box('b' .. i, {i, -0.0, 2}, 0.5)\n"
            "    b:rotate('z', 180); g:add_child(b); mv:add_child(b) end\n  if i % 2 == 0 then mv:add_child(c) end\nend\n")
    path = write("bits.lua", body + RENDER)
    monkeypatch.setattr(flatten, "CHUNK", chunk)
    store_flat = load(path)[0].flat
    monkeypatch.setattr(flatten, "_compose", flatten._compose_numpy)
    numpy_flat = load(path)[0].flat
    assert store_flat.shape_matrices.tobytes() == numpy_flat.shape_matrices.tobytes()
    assert store_flat.shape_end_matrices is not None
    assert store_flat.shape_end_matrices.tobytes() == numpy_flat.shape_end_matrices.tobytes()
