"""Issue 14, class 3: a message shows what a scene's text holds without letting it act on
the terminal. Control characters (a carriage return, an ANSI escape) are escaped, and text
that is not UTF-8 shows its bad bytes as \\xNN; the message stays one line at the script's
own line."""
from __future__ import annotations

import subprocess
import sys

RENDER = "gr.render(root, 'x.png', 4, 4, {0, 0, 10}, {0, 0, -1}, {0, 1, 0}, 50, {0, 0, 0}, {})\n"


def rt(path, cwd):
    return subprocess.run([sys.executable, "-m", "raytracer", str(path)], cwd=cwd, capture_output=True,
                          text=True, errors="strict")


def test_control_characters_in_a_name_are_escaped(write, tmp_path):
    path = write("ctl.lua", "root = gr.node('root')\nlocal s = gr.sphere('\\27[31mred\\rX')\n"
                 "s:scale(0, 1, 1)\nroot:add_child(s)\n" + RENDER)
    run = rt(path, tmp_path)
    assert run.returncode == 2
    line = run.stderr.strip()
    assert "\n" not in line and "\x1b" not in line and "\r" not in line
    assert line.endswith("ctl.lua:2: node '\\x1b[31mred\\rX' has a singular transform (a scale of 0 flattens "
                         "it to nothing); use a small non-zero scale")


def test_text_that_is_not_utf8_shows_its_bytes(write, tmp_path):
    path = write("bytes.lua", "root = gr.node('root')\nlocal s = gr.sphere('caf\\233 ok')\n"
                 "s:scale(0, 1, 1)\nroot:add_child(s)\n" + RENDER)
    run = rt(path, tmp_path)
    assert run.returncode == 2
    assert "node 'caf\\xe9 ok' has a singular transform" in run.stderr


def test_an_error_message_a_script_raises_is_escaped_too(write, tmp_path):
    path = write("err.lua", "error('bad\\27[2Jthing\\n second line')\n")
    run = rt(path, tmp_path)
    assert run.returncode == 2
    assert run.stderr.strip().endswith("err.lua:1: bad\\x1b[2Jthing\\n second line")


def test_print_keeps_lines_and_tabs_but_escapes_the_rest(write, tmp_path):
    path = write("say.lua", "print('a\\255b', 1, 'x\\rY\\27[2J')\nprint('two\\nlines')\n")
    run = rt(path, tmp_path)
    assert run.stderr.startswith("a\\xffb\t1\tx\\rY\\x1b[2J\ntwo\nlines\n")
