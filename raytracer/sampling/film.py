"""Reconstruction of pixels from their samples: the box filter (each pixel the mean of the
samples inside it), which is what jittered supersampling classically means."""
from __future__ import annotations

import numpy as np


def box_filter(radiance: np.ndarray, width: int, spp: int) -> np.ndarray:
    """(rows * width * spp, 3) samples in pixel-major order -> (rows, width, 3) pixels."""
    if spp == 1:
        return radiance.reshape(-1, width, 3)
    # einsum's own reduction loop: several times faster than .mean(axis=1), and unlike a
    # matrix product it does not wake OpenBLAS threads, whose spinning would take CPU
    # from the core's tracing threads.
    pixels = np.einsum("psc->pc", radiance.reshape(-1, spp, 3), optimize=False)
    pixels *= np.float32(1.0 / spp)
    return pixels.reshape(-1, width, 3)
