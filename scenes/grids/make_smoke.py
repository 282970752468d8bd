#!/usr/bin/env python3
"""Writes scenes/grids/smoke.nrrd, the density grid of scenes/smoke.lua and docs/media.md: a
plume of smoke rising and drifting in the unit cube of its box, as 40 x 64 x 40 bytes
(x, y, z; gzip NRRD, density 0 to 255 scaled by the medium's coefficients / 255); and the
same bytes as an OpenVDB file, scenes/grids/smoke.vdb (docs/media.md, "OpenVDB files"):
one float grid 'density' whose voxels of density 0 are left inactive, as a sparse grid.

A sum of Gaussian puffs along a curve that rises through the box and bends to one side,
each puff wider than the last, broken up by value noise on three scales; seeded, so the
file is the same each time.

    python3 scenes/grids/make_smoke.py
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from raytracer.scene.grids import write_nrrd, write_vdb

NX, NY, NZ = 40, 64, 40


def value_noise(rng: np.random.Generator, cells: int, shape: tuple[int, int, int]) -> np.ndarray:
    """Smooth noise in [0, 1]: a random lattice of `cells`^3 values, trilinear on `shape`."""
    lattice = rng.uniform(0, 1, size=(cells + 1,) * 3)
    axes = [np.linspace(0, cells, n) for n in shape]
    idx = [np.minimum(a.astype(int), cells - 1) for a in axes]
    frac = [a - i for a, i in zip(axes, idx)]
    frac = [f * f * (3 - 2 * f) for f in frac]   # smoothstep between lattice points
    out = np.zeros(shape)
    for cz in (0, 1):
        for cy in (0, 1):
            for cx in (0, 1):
                w = ((frac[0] if cz else 1 - frac[0])[:, None, None] * (frac[1] if cy else 1 - frac[1])[None, :, None]
                     * (frac[2] if cx else 1 - frac[2])[None, None, :])
                out += w * lattice[np.ix_(idx[0] + cz, idx[1] + cy, idx[2] + cx)]
    return out


def smoke() -> np.ndarray:
    rng = np.random.default_rng(2026)
    z, y, x = np.meshgrid(np.linspace(0, 1, NZ), np.linspace(0, 1, NY), np.linspace(0, 1, NX), indexing="ij")
    density = np.zeros((NZ, NY, NX))
    for s in np.linspace(0.05, 0.95, 24):
        cx, cy, cz = 0.45 + 0.25 * s * s, s * 0.9 + 0.05, 0.5 - 0.1 * s
        r = 0.06 + 0.14 * s
        density += (1.0 - 0.5 * s) * np.exp(-((x - cx) ** 2 + (y - cy) ** 2 + (z - cz) ** 2) / (2 * r * r))
    noise = sum(value_noise(rng, c, (NZ, NY, NX)) * w for c, w in ((3, 0.5), (6, 0.3), (12, 0.2)))
    density *= np.clip(1.6 * noise - 0.35, 0, None)
    return 255 * density / density.max()


if __name__ == "__main__":
    here = Path(__file__).resolve().parent
    grid = smoke()
    write_nrrd(here / "smoke.nrrd", grid, kind="uchar")
    values = np.clip(np.rint(grid), 0, 255).astype(np.float32)   # the NRRD's bytes
    write_vdb(here / "smoke.vdb", values, voxel_size=1 / 32, inactive=values == 0)
    print(here / "smoke.nrrd", here / "smoke.vdb")
