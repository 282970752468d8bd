"""Reconstruction of pixels from their samples: the box filter (each pixel the mean of the
samples inside it), which is what jittered supersampling classically means."""
from __future__ import annotations

import numpy as np


def box_filter(radiance: np.ndarray, width: int, spp: int) -> np.ndarray:
    """(rows * width * spp, 3) samples in pixel-major order -> (rows, width, 3) pixels."""
    if spp == 1:
        return radiance.reshape(-1, width, 3)
    # A (1, spp) @ (pixels, spp, 3) product: several times faster than .mean(axis=1).
    weights = np.full((1, spp), 1.0 / spp, dtype=np.float32)
    return (weights @ radiance.reshape(-1, spp, 3)).reshape(-1, width, 3)
