"""Film sample positions, in pixels ((0,0) is the top-left corner of the image).

Without supersampling every pixel gets one sample at its centre, the classic look. With
spp > 1 the pixel is cut into nx x ny strata (nx * ny = spp, as square as spp allows) and
each sample is jittered inside its stratum. Jitter comes from numpy's PCG64DXSM generator
jumped ahead to the sample's global index, so sample (pixel, s) gets the same numbers
whatever the batch split, tile order or thread count.
"""
from __future__ import annotations

import math

import numpy as np


def strata(spp: int) -> tuple[int, int]:
    """(nx, ny) with nx * ny = spp and nx the largest divisor not above sqrt(spp)."""
    nx = int(math.isqrt(spp))
    while spp % nx:
        nx -= 1
    return nx, spp // nx


def _uniforms(seed: int, first: int, count: int, out: np.ndarray | None = None) -> np.ndarray:
    """count x 2 uniforms in [0,1) for global sample indices first .. first+count-1.
    PCG64DXSM makes 64 bits a step and jumps ahead in O(log n) (advance); a sample takes
    one step (two float32), so the numbers of sample k do not depend on where a batch starts."""
    bits = np.random.PCG64DXSM(seed)
    bits.advance(first)
    return np.random.Generator(bits).random((count, 2), dtype=np.float32, out=out)


class FilmSampler:
    """Samples for rows y0..y1 of a width x height image, spp a pixel, pixel-major order:
    index ((y * width) + x) * spp + s."""

    def __init__(self, width: int, spp: int, seed: int = 0, jitter: bool | None = None):
        self.width, self.spp, self.seed = width, spp, seed
        self.jitter = spp > 1 if jitter is None else jitter
        nx, ny = strata(spp)
        s = np.arange(spp)
        # Offsets within a pixel of each stratum's lower corner, and the stratum size.
        self._offset = np.stack([(s % nx) / nx, (s // nx) / ny], axis=1).astype(np.float32)
        self._size = np.array([1.0 / nx, 1.0 / ny], dtype=np.float32)
        self._rows = -1
        self._pixel: np.ndarray | None = None   # integer pixel corners, rows from 0
        self._inner: np.ndarray | None = None   # stratum corner (or centre) within its pixel

    def _pattern(self, rows: int) -> tuple[np.ndarray, np.ndarray]:
        if rows != self._rows:
            ys, xs = np.mgrid[0:rows, 0:self.width].astype(np.float32)
            pix = np.stack([xs.ravel(), ys.ravel()], axis=1)
            self._pixel = np.repeat(pix, self.spp, axis=0)
            inner = self._offset if self.jitter else self._offset + 0.5 * self._size
            self._inner = np.tile(inner, (rows * self.width, 1))
            self._rows = rows
        return self._pixel, self._inner

    def samples(self, y0: int, y1: int, out: np.ndarray | None = None) -> np.ndarray:
        """Film positions (n, 2) float32 for rows y0..y1, written into `out` when given
        (reusing a buffer saves the kernel zeroing fresh pages for every batch).

        The position within the pixel is computed on its own and added to the exact integer
        pixel corner last, so each sample's float32 value is the same whatever batch holds it."""
        pixel, inner = self._pattern(y1 - y0)
        if self.jitter:
            xy = _uniforms(self.seed, y0 * self.width * self.spp, len(pixel), out)
            xy *= self._size
            xy += inner
        elif out is not None:
            xy = out
            xy[...] = inner
        else:
            xy = inner.copy()
        xy[:, 0] += pixel[:, 0]
        xy[:, 1] += pixel[:, 1] + np.float32(y0)
        return xy
