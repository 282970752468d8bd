"""Ctrl-C stops every scene script (issue 14, class 1), with no hook slowing the script
while it runs (lua/interrupts.py): a loop in the main chunk, a loop whose errors a pcall
catches (the interrupt is raised again at every instruction until the script unwinds),
and, for a long C call that never reaches a hook, a second Ctrl-C ends the process at once.
Each ends with exit 130, the one line `rt: interrupted` and no image."""
from __future__ import annotations

import signal
import subprocess
import sys
import time

import pytest

pytestmark = pytest.mark.slow


def interrupt(path, cwd, times: int, wait: float = 0.3) -> tuple[int, str, float]:
    """Runs rt on path, sends SIGINT `times` times once the script prints, and returns
    the exit code, stderr and the seconds from the last signal to the exit."""
    proc = subprocess.Popen([sys.executable, "-m", "raytracer", str(path), "-o", "out.png"], cwd=cwd,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert proc.stderr.readline() == "looping\n"   # the script runs: the signal lands in the loop
    for _ in range(times):
        time.sleep(wait)
        proc.send_signal(signal.SIGINT)
    sent = time.monotonic()
    _, err = proc.communicate(timeout=30)
    return proc.returncode, err, time.monotonic() - sent


def test_ctrl_c_stops_a_loop_in_the_main_chunk(write, tmp_path):
    path = write("loop.lua", "print('looping')\nlocal x = 0\nwhile true do x = x + 1 end\n")
    code, err, _ = interrupt(path, tmp_path, 1)
    assert (code, err.strip()) == (130, "rt: interrupted")
    assert not (tmp_path / "out.png").exists()


def test_ctrl_c_is_not_caught_by_pcall(write, tmp_path):
    # Each pcall catches one error; the next instruction outside it fails again.
    path = write("loop.lua", "print('looping')\nlocal n = 0\n"
                 "while true do\n  pcall(function() while true do n = n + 1 end end)\n  n = 0\nend\n")
    code, err, _ = interrupt(path, tmp_path, 1)
    assert (code, err.strip()) == (130, "rt: interrupted")


def test_ctrl_c_while_gr_calls_build_a_scene(write, tmp_path):
    path = write("loop.lua", "print('looping')\nlocal root = gr.node('root')\n"
                 "while true do root:add_child(gr.nh_box('b', {0, 0, 0}, 1)) end\n")
    code, err, _ = interrupt(path, tmp_path, 1)
    assert (code, err.strip()) == (130, "rt: interrupted")


def test_a_second_ctrl_c_ends_a_long_c_call_at_once(write, tmp_path):
    # string.find with this pattern backtracks for minutes inside one C call: no Lua hook
    # runs until it returns, so the first Ctrl-C waits and the second ends the process.
    path = write("find.lua", "print('looping')\nprint((('a'):rep(40000)):find(('.-'):rep(12) .. 'b'))\n")
    code, err, after = interrupt(path, tmp_path, 2, wait=0.5)
    assert (code, err.strip()) == (130, "rt: interrupted")
    assert after < 10


def test_one_ctrl_c_ends_a_long_c_call_after_the_grace_period(write, tmp_path):
    # No second Ctrl-C: the watcher ends the process GRACE_SECONDS after the first.
    from raytracer.lua.interrupts import GRACE_SECONDS

    path = write("find.lua", "print('looping')\nprint((('a'):rep(40000)):find(('.-'):rep(12) .. 'b'))\n")
    code, err, after = interrupt(path, tmp_path, 1, wait=0.5)
    assert (code, err.strip()) == (130, "rt: interrupted")
    assert GRACE_SECONDS - 0.5 < after < GRACE_SECONDS + 10


def test_scripts_get_no_finalizers(write, tmp_path):
    # Lua runs __gc with hooks off, where no Ctrl-C could stop a loop: setmetatable refuses
    # a metatable with __gc, at the script's line; to-be-closed variables still work.
    path = write("gc.lua", "local x <close> = setmetatable({}, {__close = function() print('closed') end})\n"
                 "setmetatable({}, {__gc = function() while true do end end})\n")
    run = subprocess.run([sys.executable, "-m", "raytracer", str(path)], cwd=tmp_path, capture_output=True,
                         text=True, timeout=30)
    assert run.returncode == 2
    assert run.stderr.splitlines()[-1].endswith(
        "gc.lua:2: setmetatable: __gc finalizers are not available to scene scripts (rt could not "
        "interrupt one); use a to-be-closed variable (local x <close>) for clean-up")
    assert "closed" in run.stderr   # the error unwinds through the <close> variable
