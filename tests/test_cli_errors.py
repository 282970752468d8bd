"""The `rt` command, run as a child process (`python -m raytracer`): every bad input exits
with status 2 and exactly one line on stderr, `path:line: message`, naming the right file
and line, with no traceback and no output file. Good renders exit 0 and write the image."""
from __future__ import annotations

import os
import re
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest

LIGHT = "local l = gr.light({0, 5, 5}, {1, 1, 1}, {1, 0, 0})"
RENDER = "gr.render(root, 'out.png', 8, 6, {0, 0, 5}, {0, 0, -1}, {0, 1, 0}, 50, {0.1, 0.1, 0.1}, {l})"
HEAD = ["-- scene", "local root = gr.node('root')", LIGHT, "local s = gr.sphere('s')", "root:add_child(s)"]
BAD = len(HEAD) + 1   # the line a case's bad statement is on


def scene(*lines, render=True):
    return "\n".join(HEAD + list(lines) + ([RENDER] if render else [])) + "\n"


# (id, files, extra args, expected path (relative to the case dir), expected line, message fragment)
CASES = [
    ("tuple length", {"scene.lua": scene("gr.nh_sphere('n', {1, 2}, 1)")}, [], "scene.lua", BAD, "3-tuple expected"),
    ("bad axis", {"scene.lua": scene("s:rotate('v', 30)")}, [], "scene.lua", BAD, "Axis must be x, y or z"),
    ("plain node material", {"scene.lua": scene("root:set_material(gr.material({1, 1, 1}, {0, 0, 0}, 1))")},
     [], "scene.lua", BAD, "Geometry node expected"),
    ("nan", {"scene.lua": scene("s:translate(0/0, 0, 0)")}, [], "scene.lua", BAD, "finite"),
    ("inf", {"scene.lua": scene("s:scale(1, 1/0, 1)")}, [], "scene.lua", BAD, "finite"),
    ("wrong type", {"scene.lua": scene("s:translate(1, 'two', 3)")}, [], "scene.lua", BAD, "number expected"),
    ("dot for colon", {"scene.lua": scene("s.rotate('x', 30)")}, [], "scene.lua", BAD, "colon"),
    ("misspelt function", {"scene.lua": scene("local c = gr.cueb('c')")}, [], "scene.lua", BAD, "cube"),
    ("misspelt method", {"scene.lua": scene("s:set_matrial(nil)")}, [], "scene.lua", BAD, "set_material"),
    ("cycle", {"scene.lua": scene("local a = gr.node('a')", "root:add_child(a)", "a:add_child(root)")},
     [], "scene.lua", BAD + 2, "cycle"),
    ("missing obj", {"scene.lua": scene("root:add_child(gr.mesh('m', 'missing.obj'))")},
     [], "scene.lua", BAD, "missing.obj"),
    ("malformed obj", {"scene.lua": scene("root:add_child(gr.mesh('m', 'bad.obj'))"),
                       "bad.obj": "v 0 0 0\nv 1 0 0\nv 0 1 0\n\nf 1 2 3\nf 1 2 0\n"},
     [], "bad.obj", 6, "index 0"),
    ("no render", {"scene.lua": scene("s:translate(1, 2, 3)", render=False)}, [], "scene.lua", None, "gr.render"),
    ("empty script", {"scene.lua": ""}, [], "scene.lua", None, "gr.render"),
    ("huge image", {"scene.lua": scene("gr.render(root, 'big.png', 2000000, 2000000, {0, 0, 5}, {0, 0, -1}, "
                                       "{0, 1, 0}, 50, {0, 0, 0}, {l})", render=False)},
     [], "scene.lua", BAD, "2000000x2000000"),
    ("huge --size", {"scene.lua": scene()}, ["--size", "3000000x2000000"], "scene.lua", BAD, "3000000x2000000"),
    ("syntax error", {"scene.lua": scene("local x = (1 + ", "local y = 2")}, [], "scene.lua", None, ""),
    ("runtime error", {"scene.lua": scene("undefined_function(1)")}, [], "scene.lua", BAD, "nil"),
    ("error()", {"scene.lua": scene("error('stop here')")}, [], "scene.lua", BAD, "stop here"),
    ("error in module", {"scene.lua": scene("local lib = require('lib')"),
                         "lib.lua": "local M = {}\n\nlocal bad = gr.sphere('b')\nbad:rotate('k', 1)\nreturn M\n"},
     [], "lib.lua", 4, "Axis must be x, y or z"),
    ("pcall swallowed", {"scene.lua": scene("pcall(function() s:rotate('q', 1) end)")},
     [], "scene.lua", BAD, "Axis must be x, y or z"),
    ("error after a good render", {"scene.lua": scene(RENDER, "s:rotate('q', 1)")},
     [], "scene.lua", BAD + 1, "Axis must be x, y or z"),
    ("bad output name", {"scene.lua": scene("gr.render(root, 'out.jpg', 8, 6, {0, 0, 5}, {0, 0, -1}, "
                                            "{0, 1, 0}, 50, {0, 0, 0}, {l})", render=False)},
     [], "scene.lua", BAD, ".png"),
    ("dofile outside", {"scene.lua": scene("dofile('../x.lua')")}, [], "scene.lua", BAD, "x.lua"),
    ("zero radius", {"scene.lua": scene("gr.nh_sphere('z', {0, 0, 0}, 0)")}, [], "scene.lua", BAD, "radius"),
    ("bytecode scene", {"scene.lua": b"\x1bLuaT\x00\x19\x93\r\n\x1a\n" + b"\x00" * 30}, [], "scene.lua", None, ""),
]

LOCATED = re.compile(r"^(?P<path>[^:\n]+):(?P<line>\d+): (?P<msg>.+)$")


def _run_case(root: Path, case):
    cid, files, args, *_ = case
    d = root / re.sub(r"\W+", "_", cid) / "work"
    d.mkdir(parents=True)
    for name, text in files.items():
        p = d / name
        p.write_bytes(text if isinstance(text, bytes) else text.encode())
    (d.parent / "x.lua").write_text("print('ESCAPED')\n")
    before = set(os.listdir(d))
    r = subprocess.run([sys.executable, "-m", "raytracer", "scene.lua", "-q", *args], cwd=d,
                       capture_output=True, text=True, timeout=120)
    return r, d, set(os.listdir(d)) - before


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    """All the bad-input runs, two or four at a time (each is a fresh interpreter)."""
    root = tmp_path_factory.mktemp("cli")
    with ThreadPoolExecutor(max_workers=max(2, min(4, os.cpu_count() or 2))) as pool:
        done = list(pool.map(lambda c: _run_case(root, c), CASES))
    return {c[0]: r for c, r in zip(CASES, done)}


@pytest.mark.slow
@pytest.mark.parametrize("cid,path,line,fragment", [(c[0], c[3], c[4], c[5]) for c in CASES],
                         ids=[c[0] for c in CASES])
def test_bad_input(results, cid, path, line, fragment):
    r, d, new_files = results[cid]
    assert "Traceback" not in r.stderr and "Traceback" not in r.stdout, r.stderr
    assert r.returncode == 2, f"status {r.returncode}: {r.stderr}"
    lines = r.stderr.splitlines()
    assert len(lines) == 1, f"expected one line on stderr, got {lines}"
    m = LOCATED.match(lines[0])
    assert m, f"not 'path:line: message': {lines[0]!r}"
    assert Path(m["path"]).name == path and (d / m["path"]).resolve() == (d / path).resolve(), lines[0]
    if line is not None:
        assert int(m["line"]) == line, lines[0]
    else:
        assert int(m["line"]) >= 1
    assert fragment in m["msg"]
    assert "ESCAPED" not in r.stdout + r.stderr
    assert not new_files, f"files were written: {new_files}"


# -- errors that are not in a script -------------------------------------------------------
def test_missing_scene_file(run_rt, tmp_path):
    r = run_rt("nothere.lua", "-q", cwd=tmp_path)
    assert r.returncode == 2 and "Traceback" not in r.stderr
    lines = r.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("nothere.lua:")
    assert os.listdir(tmp_path) == []


def test_unwritable_output_folder(run_rt, write, tmp_path):
    write("scene.lua", scene())
    write("no", "a file where -o wants a folder")
    r = run_rt("scene.lua", "-q", "-o", "no/such/folder/out.png", cwd=tmp_path)
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert len(r.stderr.splitlines()) == 1 and r.stderr.startswith("rt: cannot write 'no/such/folder/out.png'")
    assert sorted(os.listdir(tmp_path)) == ["no", "scene.lua"]


def test_unwritable_output_from_the_script_names_the_render_line(run_rt, write, tmp_path):
    write("scene.lua", scene("gr.render(root, 'no/dir/out.png', 8, 6, {0, 0, 5}, {0, 0, -1}, {0, 1, 0}, 50, "
                             "{0, 0, 0}, {l})", render=False))
    r = run_rt("scene.lua", "-q", cwd=tmp_path)
    assert r.returncode == 2
    assert re.match(rf"^scene\.lua:{BAD}: ", r.stderr), r.stderr


def test_exponential_instancing_is_refused_quickly(write, tmp_path):
    import resource

    write("scene.lua", "\n".join([
        "local n = gr.sphere('leaf')",
        "for i = 1, 40 do",
        "  local p = gr.node('level' .. i)",
        "  p:add_child(n)",
        "  p:add_child(n)",
        "  n = p",
        "end",
        "gr.render(n, 'o.png', 4, 4, {0, 0, 0}, {0, 0, -1}, {0, 1, 0}, 50, {0, 0, 0}, {})",
    ]) + "\n")

    def limit():  # keep a runaway child from taking the machine with it
        resource.setrlimit(resource.RLIMIT_AS, (3 << 30, 3 << 30))

    try:
        r = subprocess.run([sys.executable, "-m", "raytracer", "scene.lua", "-q"], cwd=tmp_path,
                           capture_output=True, text=True, timeout=5, preexec_fn=limit)
    except subprocess.TimeoutExpired:
        pytest.fail("still flattening after 5 s")
    assert r.returncode == 2 and "Traceback" not in r.stderr, r.stderr[-300:]
    assert re.match(r"^scene\.lua:8: ", r.stderr), r.stderr


@pytest.mark.parametrize("args", [["--size", "0x5"], ["--size", "big"], ["--spp", "0"], ["-o", "out.jpg"],
                                  ["--threads", "-1"], ["--no-such-flag"]])
def test_bad_flags(run_rt, write, tmp_path, args):
    write("scene.lua", scene())
    r = run_rt("scene.lua", "-q", *args, cwd=tmp_path)
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert sorted(os.listdir(tmp_path)) == ["scene.lua"]


# -- good runs -----------------------------------------------------------------------------
def png_size(path):
    from PIL import Image
    with Image.open(path) as im:
        return im.size


def test_good_render(run_rt, write, tmp_path):
    write("scene.lua", scene("print('from the script')"))
    r = run_rt("scene.lua", "-q", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert r.stdout == ""                     # -q: nothing on stdout; print goes to stderr
    assert "from the script" in r.stderr and "Traceback" not in r.stderr
    assert png_size(tmp_path / "out.png") == (8, 6)


@pytest.mark.slow
def test_good_render_reports_on_stdout(run_rt, write, tmp_path):
    write("scene.lua", scene())
    r = run_rt("scene.lua", "-o", "picture.png", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert "picture.png" in r.stdout
    assert png_size(tmp_path / "picture.png") == (8, 6)
    assert not (tmp_path / "out.png").exists()


def test_size_1x1(run_rt, write, tmp_path):
    write("scene.lua", scene())
    r = run_rt("scene.lua", "-q", "--size", "1x1", "-o", "one.png", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert png_size(tmp_path / "one.png") == (1, 1)


def test_exr_output(run_rt, write, tmp_path):
    write("scene.lua", scene())
    r = run_rt("scene.lua", "-q", "-o", "out.exr", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "out.exr").read_bytes()[:4] == b"\x76\x2f\x31\x01"   # the EXR magic number


def test_several_renders_with_o(run_rt, write, tmp_path):
    write("scene.lua", scene(RENDER))
    r = run_rt("scene.lua", "-q", "-o", "frame.png", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert png_size(tmp_path / "frame-1.png") == png_size(tmp_path / "frame-2.png") == (8, 6)


def test_output_is_relative_to_the_working_directory(run_rt, write, tmp_path):
    write("scenes/scene.lua", scene())
    (tmp_path / "run").mkdir()
    r = run_rt(tmp_path / "scenes" / "scene.lua", "-q", cwd=tmp_path / "run")
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "run" / "out.png").is_file()
    assert not (tmp_path / "scenes" / "out.png").exists()


def test_scene_path_in_messages_is_as_given(run_rt, write, tmp_path):
    write("scenes/scene.lua", scene("s:rotate('q', 1)"))
    r = run_rt("scenes/scene.lua", "-q", cwd=tmp_path)
    assert r.returncode == 2
    assert r.stderr.startswith(f"scenes/scene.lua:{BAD}: ")
