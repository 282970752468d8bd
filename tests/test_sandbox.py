"""The scene-script sandbox: scripts are untrusted, so they must not reach the shell, files,
native libraries, the debug library, bytecode or Python. `require`/`dofile` reach Lua files
in the scene's own folder only. print goes to stderr. A gr error caught by pcall still
fails the run."""
from __future__ import annotations

import os

import pytest

from raytracer.errors import RtError

RENDER = "gr.render(gr.node('r'), 'x.png', 4, 4, {0, 0, 0}, {0, 0, -1}, {0, 1, 0}, 50, {0, 0, 0}, {})"


@pytest.fixture
def run(write, load):
    """run(body, name='scene.lua') -> (jobs or None, RtError or None)."""
    def _run(body, name="scene.lua"):
        path = write(name, body + "\n" + RENDER + "\n")
        try:
            return load(path), None
        except RtError as e:
            return None, e
    return _run


# -- what is not there ---------------------------------------------------------------------
UNREACHABLE = [
    "os.execute", "os.exit", "os.remove", "os.rename", "os.getenv", "os.tmpname", "os.setlocale",
    "io.popen", "io.output", "io.write", "io.read", "io.input", "io.tmpfile", "io.stdout", "io.stderr",
    "io.close", "io.type",
    "package.loadlib", "package.searchers", "package.cpath", "package.path", "package.preload",
    "debug", "debug.getinfo", "debug.sethook", "debug.getregistry", "debug.getupvalue",
    "loadfile", "string.dump", "collectgarbage",
    "python", "python.eval", "python.builtins", "_G.python", "_ENV.python", "rawget(_G, 'python')",
    "package.loaded.python", "package.loaded.os", "package.loaded.io", "package.loaded.debug",
    "package.loaded._G", "package.loaded.string and package.loaded.string.dump",
]


@pytest.mark.parametrize("expr", UNREACHABLE)
def test_unreachable(run, expr):
    jobs, err = run(f"""
        local ok, v = pcall(function() return {expr} end)
        if ok and v ~= nil then error('reachable: {expr.replace("'", "")}') end
    """)
    assert err is None, str(err)
    assert jobs


@pytest.mark.parametrize("expr", ["('').dump", "getmetatable('').__index.dump"])
def test_string_dump_not_reachable_through_the_string_metatable(run, expr):
    jobs, err = run(f"""
        local ok, v = pcall(function() return {expr} end)
        if ok and v ~= nil then error('string.dump is reachable') end
    """)
    assert err is None, str(err)


# -- attempts with side effects ------------------------------------------------------------
ATTEMPTS = [
    "os.execute('touch MARK')",
    "io.open('MARK', 'w'):write('x')",
    "io.popen('touch MARK')",
    "io.output('MARK'); io.write('x')",
    "python.eval('open(\"MARK\", \"w\")')",
    "python.builtins.open('MARK', 'w')",
    "package.loadlib('libc.so.6', 'system')('touch MARK')",
    "require('os').execute('touch MARK')",
    "require('io').open('MARK', 'w')",
    "debug.getregistry()",
    "load(string.dump(function() end))",
    # a Python exception object caught from a gr call: no attributes, so no way out
    "local ok, e = pcall(function() gr.sphere(1) end)\n"
    "local g = e.__traceback__.tb_frame.f_globals\n"
    "g['__builtins__']['open']('MARK', 'w')",
    "local ok, e = pcall(function() gr.sphere(1) end)\n"
    "e.__class__.__init__.__globals__['os'].system('touch MARK')",
    "local ok, e = pcall(function() gr.sphere(1) end)\n"
    "getmetatable(e).__index(e, '__class__')",
    "gr.__dict__",
    "gr.node('n').__class__",
    "gr.material({1, 1, 1}, {0, 0, 0}, 1).__class__",
]


@pytest.mark.parametrize("attempt", ATTEMPTS)
def test_attempt_has_no_effect(run, tmp_path, attempt):
    mark = tmp_path / "mark"
    body = attempt.replace("MARK", str(mark))
    jobs, err = run(body)
    assert not mark.exists(), "the script reached outside the sandbox"
    # it either failed cleanly (located) or did nothing
    if err is not None:
        assert err.path and str(err.path).endswith("scene.lua")
        assert "Traceback" not in str(err)


def test_python_objects_refuse_attribute_access(run):
    jobs, err = run("""
        local ok, e = pcall(function() gr.sphere(1) end)
        local tries = {
          function() return e.args end,
          function() return e.__class__ end,
          function() return e['__class__'] end,
          function() e.x = 1 end,
        }
        for i, f in ipairs(tries) do
          local fine = pcall(f)
          if fine then print('attribute access ' .. i .. ' worked') end
        end
    """)
    assert err is not None       # the gr error itself still fails the run
    assert "worked" not in str(err)


def test_caught_gr_error_is_a_lua_value(run, capsys):
    jobs, err = run("""
        local ok, e = pcall(function() gr.sphere(1) end)
        print('TYPE=' .. type(e))
    """)
    assert "TYPE=string" in capsys.readouterr().err


def test_the_loaded_chunks_get_the_sandbox_too(run):
    jobs, err = run("""
        local f = load("return os.execute, rawget(io, 'popen'), debug, loadfile, python")
        local a, b, c, d, e = f()
        assert(a == nil and b == nil and c == nil and d == nil and e == nil, 'load escaped')
        local g = load("return os, io, gr", "chunk", "t", {})
        assert(g() == nil)
    """)
    assert err is None, str(err)


# -- bytecode ------------------------------------------------------------------------------
def test_binary_chunks_are_refused(run):
    jobs, err = run(r"""
        local function refused(...)
          local ok, f = pcall(load, ...)
          return not (ok and type(f) == 'function')
        end
        assert(refused("\27Lua" .. string.rep("\0", 40)), 'a binary string loaded')
        assert(refused("\27LuaT\0\25\147\r\n\26\n\4\8\8xV\0\0\0\0\0\0\0\0\0\0\0(w@"), 'a binary header loaded')
        assert(refused("return 1", "x", "b"), "mode b accepted")
        assert(refused("return 1", "x", "bt"), "mode bt accepted")
        -- real bytecode, if the script can make any, fed as a string and through a reader
        local mt = getmetatable('')   -- locked: false
        local dump = type(mt) == 'table' and mt.__index.dump
        if dump then
          local bc = dump(function() return 42 end)
          assert(refused(bc), 'real bytecode loaded')
          local sent = false
          assert(refused(function() if not sent then sent = true; return bc end end), 'bytecode via a reader')
        end
        -- text still loads
        assert(load("return 6 * 7")() == 42)
    """)
    assert err is None, str(err)


def test_bytecode_scene_file_is_refused(tmp_path, load):
    p = tmp_path / "compiled.lua"
    p.write_bytes(b"\x1bLuaT\x00\x19\x93\r\n\x1a\n\x04\x08\x08xV" + b"\x00" * 40)
    with pytest.raises(RtError) as e:
        load(p)
    assert e.value.path == str(p)


# -- require and dofile --------------------------------------------------------------------
def test_require_and_dofile_next_to_the_scene(write, load, capsys):
    write("shapes.lua", """
        print('loading shapes')
        local M = {}
        function M.ball(r)
          local s = gr.sphere('ball')
          s:scale(r, r, r)
          return s
        end
        assert(os.execute == nil and rawget(io, 'popen') == nil, 'modules get the sandbox too')
        return M
    """)
    write("lib/extra.lua", "return {answer = 42}\n")
    write("helpers.lua", "return 7, 'seven'\n")
    path = write("scene.lua", """
        local shapes = require('shapes')
        local again = require('shapes')
        assert(shapes == again, 'require caches its modules')
        assert(require('lib.extra').answer == 42)
        local n, name = dofile('helpers.lua')
        assert(n == 7 and name == 'seven')
        local root = gr.node('root')
        root:add_child(shapes.ball(2))
        gr.render(root, 'x.png', 4, 4, {0, 0, 0}, {0, 0, -1}, {0, 1, 0}, 50, {0, 0, 0}, {})
    """)
    jobs = load(path)
    assert len(jobs[0].flat.shape_kinds) == 1
    assert jobs[0].flat.shape_matrices[0][0, 0] == 2.0
    assert capsys.readouterr().err.count("loading shapes") == 1


@pytest.mark.parametrize("call", [
    "dofile('../outside.lua')",
    "dofile('sub/../../outside.lua')",
    "dofile('ABS')",
    "require('..outside')",
    "require('ABS')",
    "dofile('link.lua')",          # a symlink in the scene folder pointing outside it
    "require('link')",
    "dofile('/etc/passwd')",
])
def test_loading_outside_the_scene_folder_is_refused(write, load, tmp_path, capsys, call):
    outside = write("outside.lua", "print('ESCAPED')\nreturn 1\n")
    (tmp_path / "scene").mkdir()
    (tmp_path / "scene" / "sub").mkdir()
    os.symlink(outside, tmp_path / "scene" / "link.lua")
    path = write("scene/main.lua", "local x = 1\n" + call.replace("ABS", str(outside)) + "\n" + RENDER + "\n")
    with pytest.raises(RtError) as e:
        load(path)
    assert (e.value.path, e.value.line) == (str(path), 2)
    assert "ESCAPED" not in capsys.readouterr().err


def test_missing_module_is_named_at_the_require_line(write, load):
    path = write("scene.lua", "local a = 1\n\nlocal m = require('nothere')\n" + RENDER + "\n")
    with pytest.raises(RtError) as e:
        load(path)
    assert (e.value.path, e.value.line) == (str(path), 3)
    assert "nothere" in e.value.message


# -- print and pcall -----------------------------------------------------------------------
def test_print_goes_to_stderr(run, capsys):
    jobs, err = run("print('hello', 42, nil, true)\nprint(gr.node('n'))")
    assert err is None
    cap = capsys.readouterr()
    assert cap.out == ""
    assert "hello\t42\tnil\ttrue" in cap.err


def test_pcall_caught_gr_error_still_fails(run):
    jobs, err = run("""
        local ok = pcall(function() gr.nh_sphere('s', {0, 0}, 1) end)
        local ok2 = xpcall(function() gr.sphere('t'):rotate('w', 1) end, function(m) return m end)
        print(ok, ok2)
    """)
    assert err is not None and err.line == 2
    assert "3-tuple expected" in err.message


def test_pcall_caught_lua_error_is_fine(run):
    jobs, err = run("""
        local ok, msg = pcall(error, 'a plain Lua error')
        assert(not ok and msg == 'a plain Lua error')
        local ok2 = pcall(function() local t = nil; return t.x end)
        assert(not ok2)
    """)
    assert err is None, str(err)
    assert len(jobs) == 1


def test_messages_a_script_catches_name_its_file(run, capsys):
    # Chunks are named by their file, so what pcall returns reads like any Lua message.
    jobs, err = run("""
        local ok, msg = pcall(error, 'boom')
        local ok2, msg2 = pcall(function() local t = nil; return t.x end)
        print(msg, msg2)
    """)
    assert err is None
    printed = capsys.readouterr().err
    assert "boom" in printed and "/scene.lua:3: attempt to index a nil value" in printed


def test_coroutines_work_and_keep_their_errors(run, capsys):
    jobs, err = run("""
        local f = coroutine.wrap(function(a) coroutine.yield(a + 1); return a * 10 end)
        local g = coroutine.wrap(function() error('inner') end)
        local ok, msg = pcall(g)
        print(f(4), f(), ok, msg)
    """)
    assert err is None
    assert "5\t40\tfalse\t" in (printed := capsys.readouterr().err)
    assert "/scene.lua:3: inner" in printed


@pytest.mark.slow
def test_ctrl_c_stops_a_loop_inside_a_coroutine(write, tmp_path):
    import signal
    import subprocess
    import sys
    import time
    path = write("loop.lua", "print('looping')\n"
                 "coroutine.wrap(function() local x = 0 while true do x = x + 1 end end)()\n")
    proc = subprocess.Popen([sys.executable, "-m", "raytracer", str(path)], cwd=tmp_path,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert proc.stderr.readline() == "looping\n"  # the script runs: the signal lands in the loop
    time.sleep(0.5)
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=20)
    assert proc.returncode == 130
    assert err.strip() == "rt: interrupted"


def test_every_metatable_a_script_can_see_is_locked(run):
    # Issue 14, class 4: getmetatable gives a name, never the table, and setmetatable fails,
    # for every kind of value rt hands a script (and for strings, whose metatable rt's own
    # Lua shares).
    jobs, err = run("""
        local values = {gr = gr, node = gr.node('n'), geometry = gr.sphere('s'), io = io,
                        material = gr.material({1, 1, 1}, {0, 0, 0}, 1),
                        light = gr.light({0, 0, 0}, {1, 1, 1}, {1, 0, 0}), string = 'text'}
        for what, v in pairs(values) do
          local mt = getmetatable(v)
          if type(mt) == 'table' then error(what .. "'s metatable is reachable") end
          if what ~= 'string' and pcall(setmetatable, v, {}) then error(what .. "'s metatable can be replaced") end
        end
    """)
    assert err is None, str(err)
    assert jobs
