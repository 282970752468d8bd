"""rt --watch (issue 15 item 13): renders, then again when the scene or a file it read
changes; an error is printed and the last good image kept; Ctrl-C stops with exit 0."""
from __future__ import annotations

import signal
import subprocess
import sys
import time

import numpy as np
import pytest
from PIL import Image

SCENE = """
dofile('colour.lua')
root = gr.node('root')
s = gr.sphere('s'); s:set_material(gr.material(COLOUR, {0, 0, 0}, 10)); root:add_child(s)
gr.render(root, 'out.png', 32, 32, {0, 0, 5}, {0, 0, -1}, {0, 1, 0}, 50, {1, 1, 1}, {}, {spp = 4})
"""


def centre(path):
    try:
        return tuple(int(x) for x in np.asarray(Image.open(path).convert("RGB"))[16, 16])
    except (OSError, ValueError):
        return None   # not there yet


def wait_for(predicate, timeout=30.0):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        value = predicate()
        if value:
            return value
        time.sleep(0.1)
    raise AssertionError("timed out")


def edit(path, text):
    """Write a new version (a new mtime even within the filesystem's time resolution)."""
    path.write_text(text)


@pytest.mark.slow
def test_watch_renders_again_keeps_the_last_good_image_and_stops_on_ctrl_c(tmp_path):
    (tmp_path / "s.lua").write_text(SCENE)
    colour = tmp_path / "colour.lua"
    edit(colour, "COLOUR = {1, 0, 0}\n")
    out = tmp_path / "out.png"
    p = subprocess.Popen([sys.executable, "-m", "raytracer", "--watch", "s.lua"], cwd=tmp_path,
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert wait_for(lambda: centre(out) == (255, 0, 0) and centre(out))
        time.sleep(0.5)   # the watch has begun
        edit(colour, "COLOUR = {0, 1, 0}\n")   # a file the scene read, not the scene itself
        assert wait_for(lambda: centre(out) == (0, 255, 0))
        time.sleep(0.5)
        edit(colour, "COLOUR = {0, 0, \n")      # a syntax error
        time.sleep(3.0)
        assert centre(out) == (0, 255, 0)       # the last good image stays
        edit(colour, "COLOUR = {0, 0, 1}\n")
        assert wait_for(lambda: centre(out) == (0, 0, 255))
        time.sleep(0.5)
    finally:
        p.send_signal(signal.SIGINT)
        _, err = p.communicate(timeout=30)
    assert p.returncode == 0, err
    lines = err.strip().splitlines()
    assert any(line.startswith("colour.lua:") and "unexpected symbol" in line for line in lines), err
    assert "rt: the last good image is kept; watching for a fix (Ctrl-C stops)" in lines
    assert lines[-1] == "rt: stopped watching"
    assert "Traceback" not in err


def test_watch_takes_one_scene(tmp_path):
    for name in ("a.lua", "b.lua"):
        (tmp_path / name).write_text(SCENE)
    p = subprocess.run([sys.executable, "-m", "raytracer", "--watch", "a.lua", "b.lua", "-o", "{scene}.png"],
                       cwd=tmp_path, capture_output=True, text=True)
    assert p.returncode == 2
    assert p.stderr.strip() == "rt: --watch: one scene and no --frames expected, got 2 scenes"
