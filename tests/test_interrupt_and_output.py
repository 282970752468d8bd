"""Nothing is lost: Ctrl-C during a render writes the passes finished so far (exit 130), and
an image file is written whole or not at all (temporary file + rename)."""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
from PIL import Image

from raytracer.errors import RtError
from raytracer.imageio.write import write_image

SLOW_SCENE = """\
root = gr.node('root')
m = gr.material({0.8, 0.8, 0.8}, {0.5, 0.5, 0.5}, 30, 0.5)
for i = 0, 9 do
  local s = gr.nh_sphere('s' .. i, {i * 2.5 - 11, 0, 0}, 1)
  s:set_material(m)
  root:add_child(s)
end
gr.render(root, 'slow.png', 1600, 1200, {0, 0, 20}, {0, 0, -1}, {0, 1, 0}, 50, {0.2, 0.2, 0.2},
          {gr.light({0, 10, 10}, {1, 1, 1}, {1, 0, 0})}, {spp = 64})
print('scene built')
"""


@pytest.mark.slow
def test_ctrl_c_during_a_render_writes_the_finished_passes(write, tmp_path):
    scene = write("slow.lua", SLOW_SCENE)
    preview = tmp_path / "preview.png"
    proc = subprocess.Popen([sys.executable, "-m", "raytracer", str(scene), "-q", "--preview", str(preview),
                             "--preview-every", "0.01"], cwd=tmp_path,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert proc.stderr.readline() == "scene built\n"  # the script has run; rendering starts
    # The preview appears when the first pass (1 sample a pixel) is done.
    deadline = time.monotonic() + 60
    while not preview.exists() and time.monotonic() < deadline and proc.poll() is None:
        time.sleep(0.05)
    assert preview.exists(), "no preview after the first pass"
    assert np.asarray(Image.open(preview)).shape == (1200, 1600, 3)
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert "Traceback" not in err
    line = err.strip().splitlines()[-1]
    assert line.startswith("rt: interrupted after pass ") and "samples per pixel); wrote" in line, err
    done, total = (int(x) for x in line.split("pass ")[1].split(" (")[0].split(" of "))
    assert 0 < done < total == 7   # 64 spp: passes of 1, 1, 2, 4, 8, 16, 32
    img = np.asarray(Image.open(tmp_path / "slow.png"))
    assert img.shape == (1200, 1600, 3)
    # Whole passes only: every pixel has its samples (the background gradient is never black).
    assert img.reshape(-1, 3).max(axis=1).min() > 0
    # and the file says it is partial, with the samples it has (tests/test_info_types.py)
    from raytracer.imageio.metadata import read_metadata
    spp_done = int(line.split("(")[1].split(" of ")[0])
    meta = read_metadata(tmp_path / "slow.png")
    assert (meta["rt.partial"], meta["rt.spp"], meta["rt.spp_requested"]) == ("true", str(spp_done), "64")


def test_interrupted_render_is_the_render_of_the_passes_done(write, load, monkeypatch):
    """Ctrl-C in the middle of a pass keeps the passes before it, and they are exactly a
    render with that many samples a pixel (sample values do not depend on spp)."""
    import raytracer.driver as render

    job = load(write("slow.lua", SLOW_SCENE))[0]
    real_trace = render.trace_batch
    calls = []

    def trace_then_interrupt(*args):
        calls.append(1)
        if len(calls) == 6:   # 6400-sample batches: passes of 1, 1, 2, 4 spp take 1, 1, 2, 3 calls
            raise KeyboardInterrupt
        return real_trace(*args)

    monkeypatch.setattr(render, "BATCH_SAMPLES", 160 * 10 * 4)
    monkeypatch.setattr(render, "trace_batch", trace_then_interrupt)
    settings = render.RenderSettings(width=160, height=30, spp=8)
    result = render.render_job(job, settings)
    assert (result.passes_done, result.passes_total, result.spp_done) == (3, 4, 4)
    assert not result.complete
    monkeypatch.setattr(render, "trace_batch", real_trace)
    four = render.render_job(job, render.RenderSettings(width=160, height=30, spp=4))
    assert np.array_equal(result.image, four.image)
    assert (result.layers["samples"] == 4).all()


def test_interrupt_before_the_first_pass_keeps_nothing(write, load, monkeypatch):
    import raytracer.driver as render

    job = load(write("slow.lua", SLOW_SCENE))[0]

    def interrupt(*args):
        raise KeyboardInterrupt

    monkeypatch.setattr(render, "trace_batch", interrupt)
    result = render.render_job(job, render.RenderSettings(width=16, height=12, spp=4))
    assert result.passes_done == 0 and not result.complete


def test_write_is_atomic_and_leaves_no_temporary_file(tmp_path):
    target = tmp_path / "img.png"
    target.write_bytes(b"old contents")
    write_image(target, np.full((4, 5, 3), 0.5, np.float32))
    assert Image.open(target).size == (5, 4)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["img.png"]


def test_failed_write_keeps_the_old_file(tmp_path, monkeypatch):
    target = tmp_path / "img.png"
    target.write_bytes(b"old contents")

    def failing_replace(src, dst):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, "replace", failing_replace)
    with pytest.raises(RtError, match="No space left on device"):
        write_image(target, np.zeros((2, 2, 3), np.float32))
    assert target.read_bytes() == b"old contents"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["img.png"]


def test_png_is_linear_clamped_8_bit(tmp_path):
    rgb = np.array([[[0.0, 0.5, 1.0], [-1.0, 2.0, 0.25]]], np.float32)
    write_image(tmp_path / "c.png", rgb)
    got = np.asarray(Image.open(tmp_path / "c.png"))
    # round(v * 255) after clamping, no gamma: 0.5 -> 128, 0.25 -> 64
    assert got.tolist() == [[[0, 128, 255], [0, 255, 64]]]
