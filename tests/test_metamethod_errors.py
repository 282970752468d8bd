"""Issue 14, class 2: errors raised inside a script's metamethods, whatever triggers them
(rt reading an argument, print, an error object, a coroutine), end as one line at a line
of the script, never inside rt's own Lua (`[string "<python>"]`) and never a traceback.
rt reads script tables raw, so a table's __index, __len or __pairs is not called when it
is given to gr: its raw contents are what counts."""
from __future__ import annotations

import subprocess
import sys

import pytest

RENDER = ("local s = gr.sphere('s')\ns:set_material(gr.material({1, 1, 1}, {0, 0, 0}, 1))\n"
          "local root = gr.node('root')\nroot:add_child(s)\n"
          "gr.render(root, 'x.png', 4, 4, {0, 0, 10}, {0, 0, -1}, {0, 1, 0}, 50, {0, 0, 0}, {})\n")
HOSTILE = ("local bad = {__index = function(t, k) error('in index') end, __len = function() error('in len') end,\n"
           "  __pairs = function() error('in pairs') end, __tostring = function() error('in tostring') end}\n")


def rt(path, cwd):
    return subprocess.run([sys.executable, "-m", "raytracer", str(path)], cwd=cwd, capture_output=True,
                          text=True, timeout=60)


@pytest.mark.parametrize("body, expected", [
    # print calls tostring: a __tostring that returns no string is the caller's line
    ("print(setmetatable({}, {__tostring = function() return {} end}))\n", "m.lua:1: '__tostring' must return a string"),
    ("print(setmetatable({}, {__tostring = function() error('boom') end}))\n", "m.lua:1: boom"),
    # an error object shows its __tostring, as the standalone lua does; otherwise its type
    ("error(setmetatable({}, {__tostring = function() return 'custom' end}))\n", "m.lua:1: custom"),
    ("error({code = 1})\n", "m.lua:1: error object is a table value"),
    ("error(setmetatable({}, {__tostring = function() error('x') end}))\n", "m.lua:1: error object is a table value"),
    # through coroutine.wrap (rt's own Lua re-raises it): still the script's line
    ("local f = coroutine.wrap(function() error(setmetatable({}, {__tostring = function() return 'co' end})) end)\n"
     "f()\n", "m.lua:2: co"),
    ("local f = load('error({})')\nf()\n", "m.lua:2: error object is a table value"),
    # endless recursion through metamethods: Lua's own limit, at the script's line
    ("local t\nt = setmetatable({}, {__index = function(x, k) return x[k] end})\nprint(t.a)\n",
     "m.lua:2: C stack overflow"),
    ("local t\nt = setmetatable({}, {__tostring = function(x) return tostring(x) end})\nprint(t)\n",
     "m.lua:2: C stack overflow"),
])
def test_errors_in_metamethods_are_one_line_at_the_script(write, tmp_path, body, expected):
    run = rt(write("m.lua", body), tmp_path)
    assert run.returncode == 2
    assert run.stderr.strip().splitlines()[-1].endswith(expected)
    assert "<python>" not in run.stderr and "Traceback" not in run.stderr


@pytest.mark.parametrize("call, expected", [
    ("s:translate(setmetatable({1, 2, 3}, bad))", "translate: argument 1 (tx): number expected, got a table of 3 values"),
    ("gr.sphere(setmetatable({}, bad))", "gr.sphere: argument 1 (name): string expected, got an empty table"),
    ("gr.material(setmetatable({1, 1}, bad), {0, 0, 0}, 10)",
     "gr.material: argument 1 (kd): 3-tuple expected, got a table of 2 values"),
    ("s:set_material(setmetatable({}, {__index = function() return gr.material({1, 1, 1}, {0, 0, 0}, 1) end}))",
     "set_material: argument 1 (material): material expected, got a table"),
])
def test_gr_reads_tables_raw(write, tmp_path, call, expected):
    run = rt(write("m.lua", HOSTILE + "local s = gr.sphere('s')\n" + call + "\n"), tmp_path)
    assert run.returncode == 2
    assert run.stderr.strip().endswith(f"/m.lua:4: {expected}")


def test_raw_contents_render(write, tmp_path):
    # A table whose metamethods all fail is read for what it holds: {0, 0, 10} is the eye.
    run = rt(write("m.lua", HOSTILE + RENDER.replace("{0, 0, 10}", "setmetatable({0, 0, 10}, bad)")), tmp_path)
    assert run.returncode == 0, run.stderr
    assert (tmp_path / "x.png").exists()
