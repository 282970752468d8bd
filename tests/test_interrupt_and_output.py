"""Nothing is lost: Ctrl-C during a render writes the rows finished so far (exit 130), and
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


def test_ctrl_c_during_a_render_keeps_the_finished_rows(write, tmp_path):
    scene = write("slow.lua", SLOW_SCENE)
    proc = subprocess.Popen([sys.executable, "-m", "raytracer", str(scene), "-q"], cwd=tmp_path,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert proc.stderr.readline() == "scene built\n"  # the script has run; rendering starts
    time.sleep(2.0)  # at least one 10-row batch of the 1200 (about 0.2 s each)
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert "Traceback" not in err
    line = err.strip().splitlines()[-1]
    assert line.startswith("rt: interrupted after ") and "of 1200 rows" in line, err
    done = int(line.split("after ")[1].split(" of")[0])
    assert 0 < done < 1200
    img = np.asarray(Image.open(tmp_path / "slow.png"))
    assert img.shape == (1200, 1600, 3)
    # The background gradient is never black: finished rows have colour, the rest are zero.
    assert img[:done].reshape(-1, 3).max(axis=1).min() > 0
    assert not img[done:].any()


def test_interrupt_counts_the_batch_still_being_filtered(write, load, monkeypatch):
    """Ctrl-C arriving while the helper thread still filters the previous batch: that batch
    is finished radiance, so it is kept and counted (CI once saw rows written past the count)."""
    import raytracer.render as render

    job = load(write("slow.lua", SLOW_SCENE))[0]
    real_filter, real_trace = render.box_filter, render._core.render_whitted
    calls = []

    def slow_filter(*args):
        time.sleep(0.3)
        return real_filter(*args)

    def trace_then_interrupt(*args):
        calls.append(1)
        if len(calls) == 2:
            raise KeyboardInterrupt
        return real_trace(*args)

    monkeypatch.setattr(render, "BATCH_SAMPLES", 160 * 4 * 10)  # 10-row batches
    monkeypatch.setattr(render, "box_filter", slow_filter)
    monkeypatch.setattr(render._core, "render_whitted", trace_then_interrupt)
    result = render.render_job(job, render.RenderSettings(width=160, height=120, spp=4))
    written = int(result.image.reshape(120, -1).any(axis=1).sum())
    assert 0 < result.rows_done < 120
    assert written == result.rows_done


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
