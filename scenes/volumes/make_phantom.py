"""Writes phantom.nrrd beside this script: a CT-like phantom for scenes/volume.lua, a head of
nested ellipsoids of different density in the spirit of the Shepp-Logan phantom (a skull of
density 0.6 around brain tissue of 0.2, two dark ventricles of 0, and three small lesions
denser than bone, 0.8 to 1, as a contrast agent makes them). Each ellipsoid adds its density inside it; each voxel is the mean of 2^3
points, so the boundaries are smooth enough for trilinear interpolation. The file is a
gzip-compressed NRRD of float32, x fastest, 64 samples a side over [-1, 1]^3.

    python3 scenes/volumes/make_phantom.py [N]
"""
from __future__ import annotations

import gzip
import sys
from pathlib import Path

import numpy as np

# centre (x, y, z), semi-axes (a, b, c), rotation about y in degrees, density added.
ELLIPSOIDS = [
    ((0.0, 0.0, 0.0), (0.69, 0.90, 0.80), 0, 0.6),        # the skull's outside: bone at 0.6
    ((0.0, -0.02, 0.0), (0.63, 0.84, 0.74), 0, -0.4),     # its inside: brain tissue at 0.2
    ((0.20, 0.05, 0.0), (0.11, 0.30, 0.22), -18, -0.2),   # right ventricle, 0
    ((-0.20, 0.05, 0.0), (0.15, 0.38, 0.25), 18, -0.2),   # left ventricle
    ((0.0, 0.45, 0.25), (0.12, 0.12, 0.12), 0, 0.8),      # lesions (contrast-enhanced): 1.0,
    ((0.30, -0.45, -0.2), (0.10, 0.07, 0.09), 30, 0.6),   # 0.8
    ((-0.25, -0.5, 0.3), (0.07, 0.07, 0.07), 0, 0.7),     # and 0.9
]


def phantom(n: int) -> np.ndarray:
    """The phantom at the n^3 nodes of a lattice over [-1, 1]^3 (how gr.volume places a
    grid's samples), each the mean of 2^3 points a quarter spacing about it; (z, y, x) order."""
    sub, h = 2, 2 / (n - 1)
    c = (np.linspace(-1, 1, n)[:, None] + np.array([-h / 4, h / 4])).ravel()
    z, y, x = np.meshgrid(c, c, c, indexing="ij")
    d = np.zeros(x.shape)
    for (cx, cy, cz), (a, b, cc), angle, density in ELLIPSOIDS:
        t = np.radians(angle)
        px, py, pz = x - cx, y - cy, z - cz
        rx, rz = np.cos(t) * px + np.sin(t) * pz, -np.sin(t) * px + np.cos(t) * pz
        d += density * ((rx / a) ** 2 + (py / b) ** 2 + (rz / cc) ** 2 <= 1)
    return np.round(d.reshape(n, sub, n, sub, n, sub).mean(axis=(1, 3, 5)), 6).astype(np.float32)


def write_nrrd(path: Path, grid: np.ndarray) -> None:
    nz, ny, nx = grid.shape
    header = (f"NRRD0004\ntype: float\ndimension: 3\nsizes: {nx} {ny} {nz}\nendian: little\n"
              "encoding: gzip\n\n")
    path.write_bytes(header.encode() + gzip.compress(np.ascontiguousarray(grid, "<f4").tobytes(), 9, mtime=0))


if __name__ == "__main__":
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 64
    out = Path(__file__).with_name("phantom.nrrd")
    write_nrrd(out, phantom(n))
    print(f"wrote {out} ({n}^3 samples)")
