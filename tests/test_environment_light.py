"""The environment as a light under the path tracer: a diffuse floor lit by a latitude-
longitude image shows kd / pi times the image's irradiance, computed here by numpy
quadrature of the same bilinear lookup (ext/lights/environment.h), for a smooth sky and for
a sky with a small bright sun, which only importance sampling of the image
(ext/lights/environment_sampling.h) finds at a modest sample count."""
from __future__ import annotations

import numpy as np
import pytest

from raytracer import api
from raytracer.imageio.write import write_image

KD = 0.5


def bilinear_lookup(env: np.ndarray, d: np.ndarray) -> np.ndarray:
    """numpy twin of Environment::lookup for unit directions d (..., 3)."""
    h, w, _ = env.shape
    u = 0.5 + np.arctan2(d[..., 0], -d[..., 2]) / (2 * np.pi)
    v = np.arccos(np.clip(d[..., 1], -1, 1)) / np.pi
    x, y = u * w - 0.5, v * h - 0.5
    x0, y0 = np.floor(x).astype(int), np.floor(y).astype(int)
    fx, fy = (x - x0)[..., None], (y - y0)[..., None]
    out = 0
    for j, wy in ((0, 1 - fy), (1, fy)):
        yy = np.clip(y0 + j, 0, h - 1)
        for i, wx in ((0, 1 - fx), (1, fx)):
            xx = (x0 + i) % w
            out = out + env[yy, xx] * (wx * wy)
    return out


def irradiance_up(env: np.ndarray, n: int = 600) -> np.ndarray:
    """E = integral over the upper hemisphere of L(w) cos(theta) dw (midpoint rule)."""
    theta = (np.arange(n) + 0.5) / n * (np.pi / 2)
    phi = (np.arange(2 * n) + 0.5) / (2 * n) * (2 * np.pi)
    t, p = np.meshgrid(theta, phi, indexing="ij")
    d = np.stack([np.sin(t) * np.cos(p), np.cos(t), np.sin(t) * np.sin(p)], axis=-1)
    L = bilinear_lookup(env, d)
    wgt = (np.cos(t) * np.sin(t))[..., None] * (np.pi / 2 / n) * (2 * np.pi / (2 * n))
    return (L * wgt).sum(axis=(0, 1))


def floor_radiance(tmp_path, env: np.ndarray, spp: int) -> np.ndarray:
    write_image(tmp_path / "sky.exr", env.astype(np.float32))
    scene = tmp_path / "floor.lua"
    scene.write_text(f"""
local floor = gr.rectangle('floor')
floor:set_material(gr.material{{kd = {{{KD}, {KD}, {KD}}}}})
floor:scale(50, 1, 50)
gr.render(floor, 'floor.png', 8, 8, {{0, 1, 0}}, {{0, -1, 0}}, {{0, 0, -1}}, 10, {{0, 0, 0}}, {{}},
          {{integrator = 'path', max_depth = 2, spp = {spp}, background = 'sky.exr',
            lens = {{type = 'ortho'}}}})
""")
    img = api.render(str(scene))
    return img.reshape(-1, 3).mean(axis=0)


def smooth_sky() -> np.ndarray:
    h, w = 32, 64
    v = (np.arange(h) + 0.5) / h
    u = (np.arange(w) + 0.5) / w
    vv, uu = np.meshgrid(v, u, indexing="ij")
    r = 0.6 + 0.4 * np.cos(np.pi * vv)               # brighter toward the zenith
    g = 0.5 + 0.3 * np.sin(2 * np.pi * uu)           # varies with longitude
    b = 0.4 + 0.2 * np.cos(np.pi * vv) * np.cos(2 * np.pi * uu)
    return np.stack([r, g, b], axis=-1)


def sunny_sky() -> np.ndarray:
    """A dim sky and a sun of one texel (1.4 degrees), 35 degrees from the zenith: sampled
    uniformly over the sphere, 256 samples a pixel miss its irradiance by about 7%; sampled
    by the image's brightness, by 0.1%."""
    env = np.full((64, 128, 3), 0.05)
    env[12, 40] = (16000.0, 14400.0, 12000.0)
    return env


@pytest.mark.slow
@pytest.mark.parametrize("make, spp, tol", [(smooth_sky, 64, 0.01), (sunny_sky, 256, 0.01)])
def test_a_diffuse_floor_under_an_environment_gets_its_irradiance(tmp_path, make, spp, tol):
    env = make()
    expected = KD / np.pi * irradiance_up(env)
    got = floor_radiance(tmp_path, env, spp)
    assert np.allclose(got, expected, rtol=tol), (got, expected)
