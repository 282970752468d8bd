"""Reconstruction of pixels from their samples: the box filter (each pixel the mean of the
samples inside it), which is what jittered supersampling classically means."""
from __future__ import annotations

import numpy as np


def box_filter(radiance: np.ndarray, width: int, spp: int) -> np.ndarray:
    """(rows * width * spp, 3) samples in pixel-major order -> (rows, width, 3) pixels."""
    if spp == 1:
        return radiance.reshape(-1, width, 3)
    return radiance.reshape(-1, spp, 3).mean(axis=1, dtype=np.float32).reshape(-1, width, 3)
