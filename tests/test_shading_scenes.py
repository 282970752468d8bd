"""End-to-end tests of the shading scenes (glass, textures, bumps): each is rendered through
the CLI at a small size and compared with its reference image in tests/refs/ by the mean
NVIDIA FLIP error, with the threshold and method of tests/test_scenes.py. How the
references were made and what was checked in them: tests/refs/README.md."""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

ROOT = Path(__file__).resolve().parent.parent
SCENES = ROOT / "scenes"
REFS = Path(__file__).resolve().parent / "refs"
FLIP_THRESHOLD = 0.02
REF_SIZES = {"glass": "192x108", "textures": "192x108", "bumps": "192x108", "showcase": "256x144"}


def load_png(path: Path) -> np.ndarray:
    with Image.open(path) as im:
        return np.asarray(im.convert("RGB"), dtype=np.float32) / 255.0


def mean_flip(reference: Path, test: Path) -> float:
    import flip_evaluator as flip

    ref, img = load_png(reference), load_png(test)
    assert ref.shape == img.shape, f"{test.name} is {img.shape}, its reference {ref.shape}"
    _, mean, _ = flip.evaluate(ref, img, "LDR", applyMagma=False)
    return float(mean)


def render(name: str, out: Path, *extra) -> Path:
    cmd = [sys.executable, "-m", "raytracer", str(SCENES / f"{name}.lua"), "--size", REF_SIZES[name],
           "-o", str(out), "--quiet", *extra]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, f"{' '.join(cmd)} exited {proc.returncode}:\n{proc.stderr}"
    return out


@pytest.mark.parametrize("name", sorted(REF_SIZES))
def test_shading_scene_matches_reference(name, tmp_path):
    out = render(name, tmp_path / f"{name}.png")
    err = mean_flip(REFS / f"{name}.png", out)
    assert err < FLIP_THRESHOLD, f"{name}.png: mean FLIP {err:.4f} >= {FLIP_THRESHOLD}"


@pytest.mark.parametrize("name", ["glass", "bumps"])
def test_shading_scene_is_the_same_at_any_thread_count(name, tmp_path):
    """Refraction, textures and bumps keep the image bit-identical across thread counts."""
    a = load_png(render(name, tmp_path / "a.png", "--threads", "1", "--spp", "2"))
    b = load_png(render(name, tmp_path / "b.png", "--threads", "2", "--spp", "2"))
    np.testing.assert_array_equal(a, b)


def glass_ball_shows_the_wall_inverted(img: np.ndarray) -> bool:
    """Refraction turns the wall's orange checks upside down inside the clear ball:
    orange appears below the ball's centre, where the floor is behind it."""
    h, w = img.shape[:2]
    ball = img[int(0.45 * h):int(0.65 * h), int(0.1 * w):int(0.26 * w)]
    return ((ball[..., 0] - ball[..., 2]) > 0.3).mean() > 0.1


def bump_contrast(img: np.ndarray) -> float:
    """How much rougher the noise-bumped sphere's shading is than its smooth twin's."""
    h, w = img.shape[:2]
    rough = lambda a: np.abs(np.diff(a.mean(axis=2), axis=1)).mean()
    smooth_ball = img[int(0.45 * h):int(0.55 * h), int(0.38 * w):int(0.45 * w)]
    bumpy_ball = img[int(0.45 * h):int(0.55 * h), int(0.55 * w):int(0.62 * w)]
    return rough(bumpy_ball) / rough(smooth_ball)


def test_renders_and_references_show_what_they_should(tmp_path):
    """What FLIP at this size barely sees (the bump on one small sphere scores 0.005 when
    removed): checked directly, on the references and on fresh renders."""
    for img in (load_png(REFS / "glass.png"), load_png(render("glass", tmp_path / "g.png"))):
        assert glass_ball_shows_the_wall_inverted(img)
    for img in (load_png(REFS / "bumps.png"), load_png(render("bumps", tmp_path / "b.png"))):
        assert bump_contrast(img) > 3
