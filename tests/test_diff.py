"""`rt diff` (assert_image_matches: tests/test_golden.py). Expected numbers come from numpy (RMSE, PSNR, the
pixel we changed) and from flip_evaluator called directly (FLIP)."""
from __future__ import annotations

import math

import numpy as np
import pytest
from PIL import Image

from raytracer.regress import compare


def _png(path, rgb8: np.ndarray):
    Image.fromarray(rgb8.astype(np.uint8), mode="RGB").save(path)
    return path


@pytest.fixture
def pair(tmp_path):
    """A smooth 40x30 image and a copy with one pixel (x=11, y=7) changed a lot and a
    faint overall shift: (ref path, test path, ref8, test8)."""
    y, x = np.mgrid[0:30, 0:40]
    ref = np.stack([x * 6, y * 8, (x + y) * 3], axis=-1).astype(np.uint8)
    test = ref.astype(np.int32) + 2
    test[7, 11] = [255, 0, 255]
    test = np.clip(test, 0, 255).astype(np.uint8)
    return _png(tmp_path / "ref.png", ref), _png(tmp_path / "out.png", test), ref, test


def test_metrics_agree_with_numpy_and_flip(pair):
    import flip_evaluator as flip
    ref_p, out_p, ref8, test8 = pair
    d = compare(ref_p, out_p)
    r, t = ref8 / 255.0, test8 / 255.0
    mse = np.mean((r - t) ** 2)
    assert d.rmse == pytest.approx(math.sqrt(mse), rel=1e-6)
    assert d.psnr == pytest.approx(10 * math.log10(1 / mse), rel=1e-6)
    _, mean, _ = flip.evaluate(r.astype(np.float32), t.astype(np.float32), "LDR", applyMagma=False)
    assert d.flip == pytest.approx(mean, rel=1e-6)
    assert d.worst_xy == (11, 7)
    assert d.worst_out == pytest.approx((1.0, 0.0, 1.0))
    assert d.worst_ref == pytest.approx(tuple(ref8[7, 11] / 255.0))


def test_identical_images(pair):
    ref_p = pair[0]
    d = compare(ref_p, ref_p)
    assert d.flip == 0 and d.rmse == 0 and math.isinf(d.psnr)


@pytest.mark.slow
def test_rt_diff_exit_codes_and_heatmap(pair, tmp_path, run_rt):
    ref_p, out_p, _, _ = pair
    heat = tmp_path / "heat.png"
    passing = run_rt("diff", ref_p, out_p, "--flip", "0.5", "--heatmap", heat, cwd=tmp_path)
    assert passing.returncode == 0, passing.stderr
    lines = passing.stdout.splitlines()
    assert lines[0].startswith("flip ") and lines[1].startswith("rmse ") and lines[2].startswith("psnr ")
    assert "worst  pixel x=11 y=7" in passing.stdout and lines[-1].startswith("ok: mean FLIP")
    with Image.open(heat) as im:
        hm = np.asarray(im.convert("RGB"), dtype=np.int32)
    assert hm.shape == (30, 40, 3)
    # Magma: the changed pixel is the brightest spot of the map.
    assert np.unravel_index(hm.sum(axis=2).argmax(), hm.shape[:2]) == (7, 11)
    failing = run_rt("diff", ref_p, out_p, "--flip", "0.00001", cwd=tmp_path)
    assert failing.returncode == 1 and failing.stdout.splitlines()[-1].startswith("FAIL: mean FLIP")


@pytest.mark.slow
def test_rt_diff_bad_input_exits_2_with_one_line(pair, tmp_path, run_rt):
    ref_p = pair[0]
    small = _png(tmp_path / "small.png", np.zeros((3, 4, 3)))
    cases = [
        ((ref_p, tmp_path / "nope.png"), f"{tmp_path / 'nope.png'}: no such image file"),
        ((ref_p, small), f"{small} is 4x3 but {ref_p} is 40x30: images of the same size expected"),
        ((ref_p, ref_p, "--heatmap", tmp_path / "h.jpg"), f"--heatmap: a file name ending in .png expected, got '{tmp_path / 'h.jpg'}'"),
    ]
    for args, message in cases:
        proc = run_rt("diff", *args, cwd=tmp_path)
        assert proc.returncode == 2 and proc.stderr.strip().endswith(message), proc.stderr
        assert proc.stderr.count("\n") == 1
    proc = run_rt("diff", ref_p, ref_p, "--flip", "2", cwd=tmp_path)
    assert proc.returncode == 2 and "expected a number from 0 to 1, got '2'" in proc.stderr


def test_rt_diff_exr_uses_hdr(tmp_path, run_rt):
    from raytracer.imageio.write import write_image
    rng = np.random.default_rng(0)
    a = rng.random((16, 16, 3), dtype=np.float32) * 4.0   # values above 1: HDR
    b = a.copy()
    b[3, 5] *= 3
    write_image(tmp_path / "a.exr", a)
    write_image(tmp_path / "b.exr", b)
    d = compare(tmp_path / "a.exr", tmp_path / "b.exr")
    assert d.mode == "HDR" and d.worst_xy == (5, 3)
    assert d.rmse == pytest.approx(math.sqrt(np.mean((a.astype(np.float64) - b) ** 2)), rel=1e-6)
    assert run_rt("diff", tmp_path / "a.exr", tmp_path / "a.exr", cwd=tmp_path).returncode == 0
