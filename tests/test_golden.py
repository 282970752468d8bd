"""assert_image_matches, in process and as a user meets it: a pytest run of their own tests
in a folder of their own (no rt config there), which must fail with one line naming the
mean FLIP, the threshold and three files (reference, image, heat map) and show no
PytestAssertRewriteWarning."""
from __future__ import annotations

import os
import re
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from raytracer.regress import assert_image_matches
from raytracer.regress.golden import ImageMismatch, saved_names


def _png(path: Path, rgb8: np.ndarray) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    Image.fromarray(rgb8.astype(np.uint8), mode="RGB").save(path)
    return path


@pytest.fixture
def pair(tmp_path):
    """A smooth 40x30 reference and a copy with one pixel changed a lot: (ref, out) paths."""
    y, x = np.mgrid[0:30, 0:40]
    ref = np.stack([x * 6, y * 8, (x + y) * 3], axis=-1).astype(np.uint8)
    out = ref.astype(np.int32) + 2
    out[7, 11] = [255, 0, 255]
    return _png(tmp_path / "ref.png", ref), _png(tmp_path / "out.png", np.clip(out, 0, 255)), ref


def test_a_failure_is_one_line_with_the_three_files(pair, tmp_path):
    ref_p, out_p, ref8 = pair
    assert assert_image_matches(ref8 / 255.0, ref_p, flip=0.0).flip == 0   # a linear array, as its PNG
    with pytest.raises(ImageMismatch) as e:
        assert_image_matches(out_p, ref_p, flip=0.001, heatmap_dir=tmp_path / "heat")
    image, heat = saved_names(ref_p, out_p, tmp_path / "heat")
    assert str(e.value) == (f"mean FLIP {e.value.diff.flip:.5f} > 0.001: reference {ref_p}, image {image}, "
                            f"heat map {heat}")
    assert "\n" not in str(e.value) and isinstance(e.value, AssertionError)
    assert (e.value.image, e.value.heatmap) == (image, heat)
    assert image.read_bytes() == out_p.read_bytes() and Image.open(heat).size == (40, 30)
    # once it matches again, the files of the failure go
    assert_image_matches(ref_p, ref_p, heatmap_dir=tmp_path / "heat")
    assert not image.exists() and not heat.exists()


def test_an_array_is_saved_as_the_png_it_was_compared_as(pair, tmp_path):
    ref_p, _, ref8 = pair
    img = ref8 / 255.0
    img[0:10] = 1.5   # over 1: clamped in the PNG, as rt writes it
    with pytest.raises(ImageMismatch) as e:
        assert_image_matches(img, ref_p, heatmap_dir=tmp_path)
    saved = np.asarray(Image.open(e.value.image))
    assert e.value.image.suffix == ".png" and (saved[0:10] == 255).all() and (saved[10:] == ref8[10:]).all()


def test_references_of_one_name_in_two_folders_keep_their_own_files(tmp_path):
    a = _png(tmp_path / "a" / "refs" / "x.png", np.zeros((4, 4, 3)))
    b = _png(tmp_path / "b" / "refs" / "x.png", np.full((4, 4, 3), 255))
    grey = np.full((4, 4, 3), 0.5, np.float32)
    failures = []
    for ref in (a, b):
        with pytest.raises(ImageMismatch) as e:
            assert_image_matches(grey, ref, heatmap_dir=tmp_path / "diffs")
        failures.append(e.value)
    files = {f.image for f in failures} | {f.heatmap for f in failures}
    assert len(files) == 4 and all(f.is_file() and f.name.startswith("x-") for f in files)
    assert saved_names(a, grey, tmp_path) == saved_names(tmp_path / "a/refs/../refs/x.png", grey, tmp_path)


def test_a_size_mismatch_saves_the_image(pair, tmp_path):
    ref_p, _, _ = pair
    with pytest.raises(ImageMismatch) as e:
        assert_image_matches(np.zeros((3, 4, 3), np.float32), ref_p, heatmap_dir=tmp_path / "d")
    assert re.fullmatch(rf"{re.escape(str(ref_p))}: the image is 4x3 but {re.escape(str(ref_p))} is 40x30: "
                        rf"images of the same size expected; image {re.escape(str(e.value.image))}", str(e.value))
    assert Image.open(e.value.image).size == (4, 3)


def test_a_missing_reference_says_how_to_make_it(tmp_path):
    with pytest.raises(ImageMismatch, match=r"reference .*missing\.png does not exist; run pytest with --update-refs"):
        assert_image_matches(np.zeros((2, 2, 3)), tmp_path / "missing.png")   # rt's suite loads the plugin


# -- a user's project: its own folder, its own conftest.py ------------------------------------
GOLDEN_TEST = """\
    import numpy as np
    from raytracer.regress import assert_image_matches

    def test_golden():
        img = np.full((6, 8, 3), {value}, dtype=np.float32)
        assert_image_matches(img, "refs/golden.png", flip=0.01, heatmap_dir="diffs")
"""
PLUGIN = 'pytest_plugins = ["raytracer.regress.pytest_plugin"]\n'


def _pytest(folder: Path, *args, env=None):
    return subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "test_golden.py", *args],
                          check=False, cwd=folder, capture_output=True, text=True, timeout=120,
                          env={**os.environ, **(env or {})})


def _project(tmp_path: Path, value: float, plugin: bool = True) -> Path:
    (tmp_path / "test_golden.py").write_text(textwrap.dedent(GOLDEN_TEST.format(value=value)))
    if plugin:
        (tmp_path / "conftest.py").write_text(PLUGIN)
    return tmp_path / "refs" / "golden.png"


def _failure_section(out: str) -> list[str]:
    """The lines pytest prints for the failed test, between its header and the summary."""
    lines = out.splitlines()
    start = next(i for i, x in enumerate(lines) if x.startswith("_") and "test_golden" in x)
    end = next(i for i, x in enumerate(lines) if i > start and x.startswith("="))
    return [x for x in lines[start + 1:end] if x.strip()]


@pytest.mark.slow
def test_update_refs_switch_rewrites_references_only_when_asked(tmp_path):
    """Fails without a reference, --update-refs writes it, a changed image fails without the
    switch (the reference is left alone) and is taken with it."""
    ref = _project(tmp_path, 0.25)
    first = _pytest(tmp_path)
    assert first.returncode == 1 and "--update-refs" in first.stdout and not ref.exists()
    assert _pytest(tmp_path, "--update-refs").returncode == 0
    assert np.asarray(Image.open(ref))[0, 0].tolist() == [64, 64, 64]    # round(0.25 * 255)
    assert _pytest(tmp_path).returncode == 0
    _project(tmp_path, 0.75)
    failed = _pytest(tmp_path)
    assert failed.returncode == 1 and "mean FLIP" in failed.stdout
    assert np.asarray(Image.open(ref))[0, 0].tolist() == [64, 64, 64]
    assert _pytest(tmp_path, "--update-refs").returncode == 0
    assert np.asarray(Image.open(ref))[0, 0].tolist() == [191, 191, 191]


@pytest.mark.slow
def test_a_users_failure_is_one_line_and_no_warning(tmp_path):
    _png(tmp_path / "refs" / "golden.png", np.full((6, 8, 3), 64))
    _project(tmp_path, 0.75)
    r = _pytest(tmp_path)
    assert r.returncode == 1
    section = _failure_section(r.stdout)
    assert len(section) == 1, r.stdout
    m = re.fullmatch(r"mean FLIP (\d\.\d{5}) > 0\.01: reference refs/golden\.png, image (\S+), heat map (\S+)",
                     section[0])
    assert m, section[0]
    assert float(m[1]) > 0.01 and (tmp_path / m[2]).is_file() and (tmp_path / m[3]).is_file()
    assert "regress/golden.py" not in r.stdout and "def assert_image_matches" not in r.stdout
    assert "Warning" not in r.stdout + r.stderr, r.stdout
    passing = _pytest(tmp_path, "--update-refs")
    assert passing.returncode == 0
    assert "RewriteWarning" not in passing.stdout + passing.stderr, passing.stdout


@pytest.mark.slow
def test_without_the_plugin_rt_update_refs_does_it(tmp_path):
    ref = _project(tmp_path, 0.25, plugin=False)
    r = _pytest(tmp_path)
    assert r.returncode == 1 and "RT_UPDATE_REFS=1" in r.stdout and "Warning" not in r.stdout
    assert _pytest(tmp_path, env={"RT_UPDATE_REFS": "1"}).returncode == 0 and ref.is_file()
