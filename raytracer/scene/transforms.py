"""4x4 homogeneous matrices for the gr node transforms (right-handed, angles in degrees)."""
from __future__ import annotations

import math

import numpy as np


def translation(tx: float, ty: float, tz: float) -> np.ndarray:
    m = np.eye(4)
    m[:3, 3] = (tx, ty, tz)
    return m


def scaling(sx: float, sy: float, sz: float) -> np.ndarray:
    return np.diag((sx, sy, sz, 1.0))


def rotation(axis: str, degrees: float) -> np.ndarray:
    """Right-handed rotation about 'x', 'y' or 'z' (lower case)."""
    a = math.radians(degrees)
    c, s = math.cos(a), math.sin(a)
    m = np.eye(4)
    i, j = {"x": (1, 2), "y": (2, 0), "z": (0, 1)}[axis]
    m[i, i] = c
    m[i, j] = -s
    m[j, i] = s
    m[j, j] = c
    return m
