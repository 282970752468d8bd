"""Environment importance sampling (ext/lights/environment_sampling.h) against numpy.

The references here are written from the spec, not from the core: the lat-long mapping
u = 0.5 + atan2(x, -z) / 2 pi, v = acos(y) / pi and the bilinear lookup (wrapping in
longitude, clamping at the poles) are re-implemented in numpy; the texel weights are
max-luminance over the 3x3 neighbourhood plus 1e-3 of their solid-angle mean, times
sin(theta) of the row centre; integrals over the sphere are midpoint quadratures over
(theta, phi) grids, aligned with the texels where the integrand is piecewise constant so
the quadrature is exact there."""
from __future__ import annotations

import math

import numpy as np
import pytest

from raytracer import _core

LUM = np.array([0.2126, 0.7152, 0.0722])


# --- numpy references ----------------------------------------------------------------------

def uv_of(d):
    u = 0.5 + np.arctan2(d[:, 0], -d[:, 2]) / (2 * np.pi)
    v = np.arccos(np.clip(d[:, 1], -1, 1)) / np.pi
    return u, v


def dirs_of(theta, phi):
    st = np.sin(theta)
    return np.stack([st * np.sin(phi), np.cos(theta), -st * np.cos(phi)], axis=-1)


def lookup(env, d):
    """Bilinear lookup as environment.h documents it, in numpy."""
    h, w, _ = env.shape
    u, v = uv_of(d)
    x, y = u * w - 0.5, v * h - 0.5
    x0, y0 = np.floor(x).astype(int), np.floor(y).astype(int)
    fx, fy = (x - x0)[:, None], (y - y0)[:, None]
    e = env.astype(np.float64)

    def texel(yy, xx):
        return e[np.clip(yy, 0, h - 1), xx % w]

    return ((1 - fy) * ((1 - fx) * texel(y0, x0) + fx * texel(y0, x0 + 1))
            + fy * ((1 - fx) * texel(y0 + 1, x0) + fx * texel(y0 + 1, x0 + 1)))


def reference_weights(env):
    h, w, _ = env.shape
    lum = np.maximum(env.astype(np.float64) @ LUM, 0)
    m = lum.copy()
    for dy in (-1, 0, 1):
        rows = np.clip(np.arange(h) + dy, 0, h - 1)
        for dx in (-1, 0, 1):
            m = np.maximum(m, np.roll(lum[rows], -dx, axis=1))
    sin_c = np.sin(np.pi * (np.arange(h) + 0.5) / h)[:, None]
    mean_m = (m * sin_c).sum() / (sin_c.sum() * w)
    floor = 1e-3 * mean_m if mean_m > 0 else 1.0
    return (m + floor) * sin_c


def reference_pdf(env, d):
    h, w, _ = env.shape
    wts = reference_weights(env)
    u, v = uv_of(d)
    i = np.clip(np.floor(u * w).astype(int), 0, w - 1)
    j = np.clip(np.floor(v * h).astype(int), 0, h - 1)
    return wts[j, i] / wts.sum() * w * h / (2 * np.pi ** 2 * np.sin(v * np.pi))


def grid(nt, nphi):
    """Midpoints (theta, phi) of an nt x nphi grid and each cell's solid angle, flattened."""
    theta = (np.arange(nt) + 0.5) * np.pi / nt
    phi = -np.pi + (np.arange(nphi) + 0.5) * 2 * np.pi / nphi
    t, p = np.meshgrid(theta, phi, indexing="ij")
    dw = np.sin(t) * (np.pi / nt) * (2 * np.pi / nphi)
    return dirs_of(t, p).reshape(-1, 3), dw.reshape(-1)


def random_dirs(rng, n):
    d = rng.normal(size=(n, 3))
    return d / np.linalg.norm(d, axis=1, keepdims=True)


# --- test images ---------------------------------------------------------------------------

def noise_image(h=16, w=32, seed=1):
    return np.random.default_rng(seed).random((h, w, 3)).astype(np.float32)


def sky_image(h=64, w=128):
    """A blue gradient sky, a dark ground and a small very bright sun at theta ~ 40 deg."""
    v = (np.arange(h) + 0.5) / h
    img = np.zeros((h, w, 3), np.float32)
    img[:] = (np.array([0.3, 0.5, 1.0]) * (1 - v)[:, None, None] * 0.5).astype(np.float32)
    img[v > 0.5] = [0.05, 0.04, 0.03]
    img[13:15, 40:42] = [800.0, 700.0, 500.0]
    return img


def single_texel_image(h=16, w=32, j=5, i=10):
    img = np.zeros((h, w, 3), np.float32)
    img[j, i] = [10.0, 10.0, 10.0]
    return img


IMAGES = {
    "noise": noise_image,
    "sky": sky_image,
    "single": single_texel_image,
    "black": lambda: np.zeros((8, 16, 3), np.float32),
    "one_row": lambda: noise_image(1, 8),
    "one_column": lambda: noise_image(8, 1),
}


# --- tests ---------------------------------------------------------------------------------

def test_lookup_binding_matches_numpy_reference():
    env = noise_image()
    d = random_dirs(np.random.default_rng(2), 2000)
    assert np.allclose(_core.testing.environment_lookup(env, d), lookup(env, d), rtol=1e-6, atol=1e-7)


@pytest.mark.parametrize("name", sorted(IMAGES))
def test_pdf_matches_independent_construction(name):
    env = IMAGES[name]()
    d = random_dirs(np.random.default_rng(3), 5000)
    # func is stored as float32: relative error ~1e-7
    assert np.allclose(_core.testing.environment_pdf(env, d), reference_pdf(env, d), rtol=1e-5)


@pytest.mark.parametrize("name", sorted(IMAGES))
def test_pdf_integrates_to_one(name):
    env = IMAGES[name]()
    h, w, _ = env.shape
    # 4x the texel grid: every cell lies in one texel, where pdf * sin(theta) is constant.
    d, dw = grid(4 * h, 4 * w)
    total = (_core.testing.environment_pdf(env, d) * dw).sum()
    # pdf = p_uv / (2 pi^2 sin(theta)) and dw = sin(theta) dtheta dphi: the product is p_uv du dv,
    # constant over each cell, so this midpoint sum is exact to rounding.
    assert total == pytest.approx(1.0, rel=1e-9)


@pytest.mark.parametrize("name", sorted(IMAGES))
def test_samples_are_unit_and_carry_their_pdf(name):
    env = IMAGES[name]()
    u = np.random.default_rng(4).random((20000, 2))
    s = _core.testing.environment_sample(env, u)
    d, pdf = s[:, :3], s[:, 3]
    assert np.allclose(np.linalg.norm(d, axis=1), 1.0, atol=1e-12)
    assert np.all(pdf > 0)
    assert np.allclose(pdf, _core.testing.environment_pdf(env, d), rtol=1e-9)


def test_sample_inverts_the_lookup_mapping():
    # A constant image: each row's conditional is uniform, so the longitude u of a sample is u2
    # itself, and its row is picked with probability proportional to sin(row centre).
    env = np.ones((8, 16, 3), np.float32)
    u = np.random.default_rng(5).uniform(1e-6, 1 - 1e-6, size=(5000, 2))
    s = _core.testing.environment_sample(env, u)
    uu, vv = uv_of(s[:, :3])
    assert np.allclose(uu, u[:, 1], atol=1e-12)
    sin_c = np.sin(np.pi * (np.arange(8) + 0.5) / 8)
    cdf = np.concatenate([[0], np.cumsum(sin_c) / sin_c.sum()])
    row = np.searchsorted(cdf, u[:, 0], side="right") - 1
    expected_v = (row + (u[:, 0] - cdf[row]) / (cdf[row + 1] - cdf[row])) / 8
    assert np.allclose(vv, expected_v, atol=1e-9)


@pytest.mark.parametrize("name", ["sky", "noise"])
def test_histogram_matches_pdf_integral_over_cells(name):
    env = IMAGES[name]()
    h, w, _ = env.shape
    nt, nphi = 12, 24  # cells not aligned with the texels
    n = 300_000
    s = _core.testing.environment_sample(env, np.random.default_rng(6).random((n, 2)))
    u, v = uv_of(s[:, :3])
    ci = np.clip((v * nt).astype(int), 0, nt - 1) * nphi + np.clip((u * nphi).astype(int), 0, nphi - 1)
    counts = np.bincount(ci, minlength=nt * nphi)
    # integral of pdf over each cell: a grid fine enough to be aligned with both cells and texels
    ft, fp = math.lcm(nt, h) * 2, math.lcm(nphi, w) * 2
    d, dw = grid(ft, fp)
    p = (_core.testing.environment_pdf(env, d) * dw).reshape(nt, ft // nt, nphi, fp // nphi).sum(axis=(1, 3)).ravel()
    expected = p * n
    keep = expected > 5
    assert keep.sum() > 100
    chi2 = ((counts[keep] - expected[keep]) ** 2 / expected[keep]).sum()
    dof = keep.sum() - 1
    assert chi2 < dof + 6 * math.sqrt(2 * dof), (chi2, dof)
    assert counts[~keep].sum() <= max(30, 3 * expected[~keep].sum())


def test_pdf_positive_and_bounded_wherever_lookup_is_lit():
    # Mostly black with a few lit texels: the bilinear lookup is lit around each of them.
    rng = np.random.default_rng(7)
    env = np.zeros((16, 32, 3), np.float32)
    for j, i in [(0, 3), (5, 31), (9, 0), (15, 17), (7, 12)]:
        env[j, i] = rng.random(3) * 5 + 0.1
    d = random_dirs(rng, 200_000)
    lum = lookup(env, d) @ LUM
    pdf = _core.testing.environment_pdf(env, d)
    lit = lum > 0
    assert lit.sum() > 1000
    assert np.all(pdf[lit] > 0)
    # L / pdf is bounded because a texel's weight bounds the lookup inside it:
    # lum / pdf <= 2 pi^2 (sum of weights) / (W H) * sin(theta) / sin(theta_centre) <= twice that.
    bound = 2 * 2 * np.pi ** 2 * reference_weights(env).sum() / env[..., 0].size
    assert np.max(lum[lit] / pdf[lit]) <= bound * (1 + 1e-6)


def test_single_bright_texel_draws_nearly_all_samples():
    j0, i0 = 5, 10
    env = single_texel_image(j=j0, i=i0)
    s = _core.testing.environment_sample(env, np.random.default_rng(8).random((50_000, 2)))
    u, v = uv_of(s[:, :3])
    j, i = (v * 16).astype(int), (u * 32).astype(int)
    near = (np.abs(j - j0) <= 1) & (np.abs(i - i0) <= 1)
    assert near.mean() > 0.99


def bilinear_weights(coord, n, wrap):
    """(len(coord), n) weights of the texels in the lookup's interpolation at texel coordinates."""
    x = coord * n - 0.5
    x0 = np.floor(x).astype(int)
    f = x - x0
    wts = np.zeros((len(coord), n))
    for k, wk in ((x0, 1 - f), (x0 + 1, f)):
        idx = k % n if wrap else np.clip(k, 0, n - 1)
        np.add.at(wts, (np.arange(len(coord)), idx), wk)
    return wts


def test_mean_luminance_is_the_sphere_average_of_the_lookup():
    # On a (theta, phi) grid the bilinear lookup separates: L = Wy @ lum @ Wx.T.
    nt, nphi = 8192, 1024
    theta = (np.arange(nt) + 0.5) * np.pi / nt
    u = (np.arange(nphi) + 0.5) / nphi
    dw = (np.sin(theta) * (np.pi / nt))[:, None] * (2 * np.pi / nphi)
    for env in (noise_image(), sky_image(), noise_image(5, 7, seed=3)):
        h, w, _ = env.shape
        lum = env.astype(np.float64) @ LUM
        grid_lum = bilinear_weights(theta / np.pi, h, False) @ lum @ bilinear_weights(u, w, True).T
        a, b = np.arange(0, nt, 997), np.arange(0, nphi, 101)  # the separable form is the lookup
        t, p = np.meshgrid(theta[a], 2 * np.pi * (u[b] - 0.5), indexing="ij")
        direct = lookup(env, dirs_of(t, p).reshape(-1, 3)) @ LUM
        assert np.allclose(grid_lum[np.ix_(a, b)].ravel(), direct, rtol=1e-9)
        expected = (grid_lum * dw).sum() / (4 * np.pi)
        assert _core.testing.environment_mean_luminance(env) == pytest.approx(expected, rel=1e-6)
    assert _core.testing.environment_mean_luminance(np.zeros((4, 8, 3), np.float32)) == 0.0


@pytest.mark.slow
def test_irradiance_estimate_agrees_with_quadrature_and_beats_uniform_sampling():
    env = sky_image()
    d, dw = grid(768, 1536)
    reference = (lookup(env, d) * np.maximum(d[:, 1:2], 0) * dw[:, None]).sum(axis=0)

    n = 20_000
    rng = np.random.default_rng(9)
    s = _core.testing.environment_sample(env, rng.random((n, 2)))
    f_is = lookup(env, s[:, :3]) * np.maximum(s[:, 1:2], 0) / s[:, 3:4]
    du = random_dirs(rng, n)
    f_uni = lookup(env, du) * np.maximum(du[:, 1:2], 0) * (4 * np.pi)

    est, se = f_is.mean(axis=0), f_is.std(axis=0) / math.sqrt(n)
    assert np.all(np.abs(est - reference) < 4 * se + 1e-3 * reference), (est, reference, se)
    assert np.all(f_is.var(axis=0) * 10 < f_uni.var(axis=0))


def test_bad_environment_shape_is_refused():
    with pytest.raises(ValueError, match="shape"):
        _core.testing.environment_pdf(np.zeros((4, 8), np.float32), np.zeros((1, 3)))
    with pytest.raises(ValueError, match="shape"):
        _core.testing.environment_sample(np.zeros((4, 8, 3), np.float32), np.zeros((3, 3)))
