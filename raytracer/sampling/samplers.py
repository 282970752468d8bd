"""Camera samples: which samples each pixel gets, and their film, lens and time values.

Every value is u(seed, pixel, sample, dimension) from sampling/sequences.py (numpy) and
ext/sampling/sampler.h (C++), the same pure function, so sample (pixel, s) is the same
whatever batch, pass, tile or thread computes it. A render's camera dimensions are made by
the core as it traces (`_core.CameraSampler` says how; in numpy the Owen-scrambled Sobol
costs about 0.75 s per million samples, more than tracing them); `CameraSampler.samples`
gets them for the caller (`_core.testing.camera_samples`), and `camera_samples_reference`
below is the numpy definition both are tested against.

Samplers:
  sobol        Owen-scrambled Sobol (the default: its error falls faster than 1/sqrt(spp)
               on smooth pixels, any spp works, and any prefix of a pixel's samples, such
               as a progressive pass or an adaptive stop, is well spread)
  stratified   nx x ny jittered strata (nx * ny = spp, as square as spp allows), visited in
               a per-pixel random order; lens and time are independent uniforms
With one sample a pixel the film position is the pixel centre (the classic look).
"""
from __future__ import annotations

import math

import numpy as np

from raytracer import _core
from raytracer.sampling import sequences as sq

SAMPLERS = sq.SAMPLERS
DEFAULT_SAMPLER = "sobol"


def strata(spp: int) -> tuple[int, int]:
    """(nx, ny) with nx * ny = spp and nx the largest divisor not above sqrt(spp)."""
    nx = int(math.isqrt(spp))
    while spp % nx:
        nx -= 1
    return nx, spp // nx


class CameraSampler:
    """Samples first .. first+per_pixel-1 of each of a list of pixels, pixel-major, with
    the shutter interval applied to the time dimension."""

    def __init__(self, width: int, spp: int, seed: int = 0, sampler: str = DEFAULT_SAMPLER,
                 shutter: tuple[float, float] = (0.0, 0.0), threads: int = 0, lens: bool = True):
        """lens=False: the camera ignores lens u, v (they are left at 0.5, saving their cost).
        threads: samples() only (a render makes its samples on the tracing threads)."""
        self.width, self.spp = width, spp
        self.seed = sq.fold_seed(seed)
        self.kind = SAMPLERS[sampler]
        self.shutter = (float(shutter[0]), float(shutter[1]))
        self.threads = threads
        # The dimensions worth computing: time only with an open shutter (which also needs
        # the lens pair before it), lens only for a camera with a lens.
        self.dims = 5 if self.shutter[1] > self.shutter[0] else 4 if lens else 2
        self.core = _core.CameraSampler(self.kind, self.seed, width, spp, self.dims, *self.shutter)

    def samples(self, pixels: np.ndarray, first: int, per_pixel: int, film: np.ndarray | None = None,
                ids: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """(film (N, 5) float32: x, y, lens u, v, time; ids (N, 2) uint32: pixel, sample)."""
        film, ids = _core.testing.camera_samples(self.kind, self.seed, self.width, self.spp,
                                         np.ascontiguousarray(pixels, np.uint32), first, per_pixel,
                                         film, ids, self.threads, self.dims)
        shutter_time(film[:, 4], self.shutter)
        return film, ids


def shutter_time(u: np.ndarray, shutter: tuple[float, float]) -> None:
    """Map time samples in [0, 1) onto [open, close] in place (open when they are equal)."""
    t0, t1 = shutter
    if t1 == t0:
        u[...] = np.float32(t0)
        return
    u *= np.float32(t1 - t0)
    u += np.float32(t0)


def camera_samples_reference(kind: int, seed: int, width: int, spp: int, pixels: np.ndarray,
                             first: int, per_pixel: int) -> tuple[np.ndarray, np.ndarray]:
    """numpy definition of _core.testing.camera_samples (ext/sampling/camera_samples.h)."""
    pixels = np.asarray(pixels, np.uint32)
    pix = np.repeat(pixels, per_pixel)
    s = np.tile(np.arange(first, first + per_pixel, dtype=np.uint32), len(pixels))
    px, py = pix % np.uint32(width), pix // np.uint32(width)
    if spp == 1:
        ox = oy = np.full(len(pix), 0.5, np.float32)
    elif kind == sq.SOBOL:
        ox, oy = sq.sobol_value(seed, pix, s, 0), sq.sobol_value(seed, pix, s, 1)
    else:
        nx, ny = strata(spp)
        k = sq.permute(s % np.uint32(spp), spp, sq.hash3(seed, pix, 0xFFFFFFFF))
        ox = ((k % np.uint32(nx)).astype(np.float32) + sq.random_value(seed, pix, s, 0)) / np.float32(nx)
        oy = ((k // np.uint32(nx)).astype(np.float32) + sq.random_value(seed, pix, s, 1)) / np.float32(ny)
    film = np.empty((len(pix), 5), np.float32)
    for col, corner, off in ((0, px, ox), (1, py, oy)):
        c = corner.astype(np.float32)
        film[:, col] = np.minimum(c + off, np.nextafter(c + np.float32(1), np.float32(0)))
    for d in (2, 3, 4):
        film[:, d] = sq.sample_value(kind, seed, pix, s, d)
    return film, np.stack([pix, s], axis=1)
