"""4x4 homogeneous matrices for the gr node transforms (right-handed, angles in degrees),
and their products in a fixed arithmetic: the same sums as lua/dag.lua's mul, never BLAS
(which fuses multiply-adds where the CPU can, so its bits differ between machines)."""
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


def mul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise products of 3x4 affine matrices stored as 12 numbers (rows broadcast): each
    entry a0*b0 + a1*b1 + a2*b2 + a3*b3 summed left to right, as lua/dag.lua's mul."""
    a, b = np.broadcast_arrays(a, b)
    c = np.empty(a.shape)
    for i in range(3):
        a0, a1, a2, a3 = (a[:, 4 * i + k] for k in range(4))
        for j in range(3):
            c[:, 4 * i + j] = a0 * b[:, j] + a1 * b[:, 4 + j] + a2 * b[:, 8 + j] + a3 * 0.0
        c[:, 4 * i + 3] = a0 * b[:, 3] + a1 * b[:, 7] + a2 * b[:, 11] + a3
    return c


def compose(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a @ b for two 4x4 affine matrices, in mul's arithmetic."""
    m = np.eye(4)
    m[:3] = mul(a[:3].reshape(1, 12), b[:3].reshape(1, 12)).reshape(3, 4)
    return m
