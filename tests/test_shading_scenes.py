"""More tests of the shading scenes (glass, textures, bumps, showcase) than the reference
comparison every bundled scene gets in tests/test_scenes.py: the same image at any thread
count, and what the images must show where FLIP barely sees it. How the references were
made and what was checked in them: tests/refs/README.md."""
from __future__ import annotations

import numpy as np
import pytest
from test_scenes import REFS, load_png, render_scene


@pytest.mark.slow
@pytest.mark.parametrize("name", ["glass", "bumps"])
def test_shading_scene_is_the_same_at_any_thread_count(name, tmp_path):
    """Refraction, textures and bumps keep the image bit-identical across thread counts."""
    a = load_png(render_scene(name, tmp_path / "a.png", "--threads", "1", "--spp", "2"))
    b = load_png(render_scene(name, tmp_path / "b.png", "--threads", "2", "--spp", "2"))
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


@pytest.mark.slow
def test_renders_and_references_show_what_they_should(tmp_path):
    """What FLIP at this size barely sees (the bump on one small sphere scores 0.005 when
    removed): checked directly, on the references and on fresh renders."""
    for img in (load_png(REFS / "glass.png"), load_png(render_scene("glass", tmp_path / "g.png"))):
        assert glass_ball_shows_the_wall_inverted(img)
    for img in (load_png(REFS / "bumps.png"), load_png(render_scene("bumps", tmp_path / "b.png"))):
        assert bump_contrast(img) > 3
