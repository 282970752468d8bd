"""Glossy reflection and transmission (gr.material{roughness = r}, ext/shading/glossy.h).

The lobe: microfacet normals m from GGX with alpha = r^2, drawn with density
D(m) cos(theta_m), whose closed-form distribution is P(theta_m <= t) = tan^2 t / (alpha^2 +
tan^2 t). At normal incidence the reflected ray makes the angle 2 theta_m with the normal
(folded back about the surface beyond 90 degrees), so its mean cosine is the integral of
|cos 2t| against that distribution, computed here with numpy."""
from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from test_area_lights import RECTANGLE, SPHERE, radiance, row, scale, scene_of, translate

from raytracer import _core

ROOT = Path(__file__).resolve().parent.parent


def closed_form_cdf(t, alpha):
    return np.tan(t) ** 2 / (alpha ** 2 + np.tan(t) ** 2)


@pytest.mark.parametrize("roughness", [0.2, 0.5, 0.8])
def test_reflected_lobe_angles_follow_ggx(roughness):
    alpha = roughness ** 2
    u = np.random.default_rng(7).uniform(0, 1, (200000, 2))
    r = _core.testing.glossy_directions([0, -1, 0], [0, 1, 0], roughness, u)
    np.testing.assert_allclose(np.linalg.norm(r, axis=1), 1, rtol=1e-12)
    assert (r[:, 1] > 0).all()                          # never below the surface
    theta_r = np.arccos(np.clip(r[:, 1], -1, 1))
    # The reflected angle is 2 theta_m, or 180 - 2 theta_m once folded (theta_m > 45 degrees):
    # P(angle <= t) = F(t / 2) + 1 - F(90 degrees - t / 2), F the closed-form CDF.
    for t in np.radians([2, 5, 10, 20, 40, 70]):
        expected = closed_form_cdf(t / 2, alpha) + 1 - closed_form_cdf(math.pi / 2 - t / 2, alpha)
        assert (theta_r <= t).mean() == pytest.approx(expected, abs=4e-3)
    # Mean direction: along the normal (the lobe is symmetric about it) ...
    assert abs(r[:, 0].mean()) < 5e-3 and abs(r[:, 2].mean()) < 5e-3
    # ... with the mean cosine of the folded lobe (numpy quadrature of the density).
    t = np.linspace(0, math.pi / 2, 400001)[1:-1]
    pdf = np.gradient(closed_form_cdf(t, alpha), t)
    mean_cos = np.trapezoid(np.abs(np.cos(2 * t)) * pdf, t) / np.trapezoid(pdf, t)
    assert r[:, 1].mean() == pytest.approx(mean_cos, abs=3e-3)


def test_oblique_lobe_is_centred_on_the_mirror_direction_at_low_roughness():
    d = np.array([1.0, -1.0, 0.0]) / math.sqrt(2)
    u = np.random.default_rng(2).uniform(0, 1, (100000, 2))
    r = _core.testing.glossy_directions(d, [0, 1, 0], 0.1, u)
    mean = r.mean(axis=0) / np.linalg.norm(r.mean(axis=0))
    np.testing.assert_allclose(mean, [1 / math.sqrt(2), 1 / math.sqrt(2), 0], atol=2e-3)
    # Spread: alpha = 0.01, so the half-vectors stay within a few hundredths of a radian.
    assert np.degrees(np.arccos(np.clip(r @ mean, -1, 1))).mean() < 3


def test_refracted_lobe_is_centred_on_snells_direction():
    d = np.array([math.sin(0.5), -math.cos(0.5), 0.0])
    eta = 1 / 1.5
    sin_t = eta * math.sin(0.5)
    snell = np.array([sin_t, -math.sqrt(1 - sin_t ** 2), 0])
    u = np.random.default_rng(4).uniform(0, 1, (100000, 2))
    t = _core.testing.glossy_directions(d, [0, 1, 0], 0.1, u, transmit=True, eta=eta)
    assert (t[:, 1] < 0).all()
    mean = t.mean(axis=0) / np.linalg.norm(t.mean(axis=0))
    np.testing.assert_allclose(mean, snell, atol=3e-3)
    # Rougher glass spreads the refracted rays wider.
    wide = _core.testing.glossy_directions(d, [0, 1, 0], 0.6, u, transmit=True, eta=eta)
    spread = lambda x: np.arccos(np.clip(x @ snell, -1, 1)).mean()
    assert spread(wide) > 4 * spread(t)


def test_white_glossy_mirror_in_a_uniform_environment_stays_uniform():
    """The lobe only moves light: a perfectly white rough mirror ball (reflect 1, kd 0)
    under a uniform background of 1 is 1 wherever it is seen."""
    kinds = [SPHERE]
    mats = [translate(0, 0, -3)]
    scene = scene_of(kinds, mats, [0], [row(reflect=(1, 1, 1), roughness=0.7, glossy_samples=8)])
    film = np.random.default_rng(5).uniform(0.3, 0.7, (2000, 2)).astype(np.float32)
    rad, counts = radiance(scene, (0, 0, 0), (0, 0, -1), film=film, up=(0, 1, 0),
                           background=(1, 1, 1))
    assert counts["secondary"] > 4 * len(film)   # the ball is hit and its rays fan out
    np.testing.assert_allclose(rad, 1, rtol=1e-6)


def test_rough_mirror_blurs_a_sharp_edge():
    """A mirror floor reflecting a half-white wall: with roughness 0 the reflected edge is a
    step, with roughness 0.5 it is spread over many pixels."""
    kinds = [RECTANGLE, RECTANGLE]
    wall = translate(0.5, 1, -3) @ np.array([[1, 0, 0, 0], [0, 0, -1, 0], [0, 1, 0, 0], [0, 0, 0, 1.0]]) @ scale(0.5, 1, 1)
    rows = [[row(reflect=(1, 1, 1), roughness=r, glossy_samples=16), row(emission=(1, 1, 1))] for r in (0, 0.5)]
    film = np.stack([np.linspace(0, 64, 64, endpoint=False) + 0.5, np.full(64, 40.5)], 1).astype(np.float32)
    cam = dict(eye=(0, 0.5, 1), view=(0, -0.3, -1), up=(0, 1, 0))
    lines = []
    for rr in rows:
        scene = scene_of(kinds, [scale(5, 1, 5), wall], [0, 1], rr)
        c = {"eye": list(cam["eye"]), "view": list(cam["view"]), "up": [0, 1, 0], "fovy": 60.0, "width": 64,
             "height": 64}
        opts = _core.IntegratorOptions(ambient=[0, 0, 0], background_top=[0, 0, 0], background_bottom=[0, 0, 0],
                                       max_depth=3, threads=1, seed=0, sampler=_core.SamplerKind.sobol)
        ids = np.stack([np.arange(64, dtype=np.uint32), np.zeros(64, np.uint32)], 1)
        lines.append(_core.testing.render_whitted(scene, c, film, opts, None, ids)[0][:, 0])
    sharp, blurred = lines
    between = lambda x: ((x > 0.05) & (x < 0.95)).sum()
    assert sharp.max() == pytest.approx(1) and between(sharp) <= 2
    assert between(blurred) >= 6


@pytest.mark.slow
def test_roughness_zero_is_todays_image_bit_for_bit(tmp_path):
    """glass.lua with roughness = 0 (and glossy_samples) written into every material table
    renders exactly as the unchanged scene does."""
    from PIL import Image
    text = (ROOT / "scenes" / "glass.lua").read_text()
    assert text.count("gr.material{") >= 3
    changed = tmp_path / "glass.lua"
    changed.write_text(text.replace("gr.material{", "gr.material{roughness = 0, glossy_samples = 4, "))
    images = []
    for name, script in (("changed", changed), ("unchanged", ROOT / "scenes" / "glass.lua")):
        out = tmp_path / f"{name}.png"
        subprocess.run([sys.executable, "-m", "raytracer", str(script), "--size", "192x108", "-q", "-o", str(out),
                        "--asset-path", str(ROOT / "scenes")], check=True, capture_output=True, timeout=120)
        images.append(np.asarray(Image.open(out).convert("RGB")))
    np.testing.assert_array_equal(images[0], images[1])
