"""PNG tone curves (raytracer/imageio/write.py): clamp (classic, default), srgb, filmic, with
exposure in stops, checked against the published formulas; EXR stays scene-linear."""
from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

from raytracer.imageio.write import tone_map, write_image

VALUES = np.array([[[0.0, 0.001, 0.0031308], [0.01, 0.18, 0.5], [1.0, 2.0, 16.0]]], np.float32)


def srgb(c):
    # IEC 61966-2-1, written out independently.
    return np.array([12.92 * v if v <= 0.0031308 else 1.055 * v ** (1 / 2.4) - 0.055 for v in c.ravel()]).reshape(c.shape)


def test_clamp_is_the_classic_curve():
    assert np.array_equal(tone_map(VALUES, "clamp"), np.clip(VALUES, 0, 1))


def test_srgb_curve():
    got = tone_map(VALUES, "srgb")
    assert np.allclose(got, srgb(np.clip(VALUES.astype(float), 0, 1)), atol=1e-6)
    assert abs(float(tone_map(np.float32([0.18]), "srgb")[0]) - 0.4613561) < 1e-5   # 18% grey


def test_filmic_rolls_highlights_off_without_clipping():
    x = VALUES.astype(float) * 0.6   # Narkowicz's pre-scale
    aces = np.clip(x * (2.51 * x + 0.03) / (x * (2.43 * x + 0.59) + 0.14), 0, 1)
    got = tone_map(VALUES, "filmic")
    assert np.allclose(got, srgb(aces), atol=1e-6)
    ramp = tone_map(np.linspace(0, 6, 100, dtype=np.float32), "filmic")
    assert (np.diff(ramp) > 0).all() and ramp[-1] < 1   # still rising at 6: highlights keep detail


def test_exposure_is_in_stops():
    assert np.allclose(tone_map(np.float32([0.1]), "clamp", exposure=2), 0.4)
    assert np.allclose(tone_map(np.float32([0.8]), "srgb", exposure=-1), srgb(np.array([0.4])), atol=1e-6)


def test_png_gets_the_curve_and_exr_stays_linear(tmp_path):
    write_image(tmp_path / "a.png", VALUES, tonemap="srgb", exposure=1)
    got = np.asarray(Image.open(tmp_path / "a.png"))
    want = np.round(srgb(np.clip(VALUES.astype(float) * 2, 0, 1)) * 255).astype(np.uint8)
    assert np.abs(got.astype(int) - want).max() <= 1
    import OpenEXR
    write_image(tmp_path / "a.exr", VALUES, tonemap="filmic", exposure=3)
    with OpenEXR.File(str(tmp_path / "a.exr")) as f:
        assert np.array_equal(f.channels()["RGB"].pixels, VALUES)


@pytest.mark.parametrize("table, flag, message", [
    ("tonemap = 'srbg'", None, "options.tonemap: one of 'clamp', 'srgb', 'filmic' expected, got 'srbg' (did you mean 'srgb'?)"),
    ("exposure = 'two'", None, "options.exposure: number expected"),
    (None, ["--tonemap", "film"], "did you mean 'filmic'"),
    (None, ["--exposure", "x"], "expected a number, got 'x'"),
])
def test_bad_tone_options(write, run_rt, tmp_path, render_nothing, table, flag, message):
    text = render_nothing.replace("{})", "{}, {" + table + "})") if table else render_nothing
    r = run_rt(write("s.lua", text), "-q", *(flag or []), cwd=tmp_path)
    # A table error is one line; a flag error is argparse's usage and then its one line.
    assert r.returncode == 2 and message in r.stderr.splitlines()[-1], r.stderr
    assert "Traceback" not in r.stderr and (flag or r.stderr.count("\n") == 1)


@pytest.mark.slow
def test_scene_table_tone_reaches_the_png(write, run_rt, tmp_path):
    # A grey sphere-free scene: the background 0.18 everywhere, through the table's srgb.
    scene = write("g.lua", 'gr.render(gr.node("n"), "g.png", 4, 4, {0,0,0}, {0,0,-1}, {0,1,0}, 50, {0,0,0}, {}, '
                           '{background = {0.18, 0.18, 0.18}, tonemap = "srgb", exposure = 1})')
    r = run_rt(scene, "-q", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    got = np.asarray(Image.open(tmp_path / "g.png"))
    assert (got == round(float(srgb(np.array([0.36]))[0]) * 255)).all()
    # The flag overrides the table.
    r = run_rt(scene, "-q", "--tonemap", "clamp", "--exposure", "0", cwd=tmp_path)
    assert (np.asarray(Image.open(tmp_path / "g.png")) == round(0.18 * 255)).all()
