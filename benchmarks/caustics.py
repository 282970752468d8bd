#!/usr/bin/env python3
"""The caustic of scenes/caustics.lua (a glass ball on a floor under a small lamp) by photon
mapping against the path tracer (issue 6: the caustic's total energy agrees within 5%).

    python3 benchmarks/caustics.py [--size 200x150] [--path-spp 4096] [--photon-spp 16]

Each integrator renders the scene to linear RGB; so does the path tracer with max_depth 2
(direct light only, the same for both). The caustic's energy is the sum, over the floor
region around the caustic, of what each image has beyond direct light; the region is a box
around where the photon image exceeds direct light by more than 2% of its peak, grown by a
tenth of the image. Prints both energies, their ratio and the seconds each render took.
"""
from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from raytracer import api

SCENE = Path(__file__).resolve().parent.parent / "scenes" / "caustics.lua"


def render(size, **kw) -> tuple[np.ndarray, float]:
    t = time.perf_counter()
    img = api.render(str(SCENE), size=size, **kw)
    return img.astype(np.float64), time.perf_counter() - t


def caustic_region(excess: np.ndarray) -> tuple[slice, slice]:
    lum = excess.mean(axis=2)
    ys, xs = np.nonzero(lum > 0.02 * lum.max())
    h, w = lum.shape
    gy, gx = h // 10, w // 10
    return slice(max(0, ys.min() - gy), min(h, ys.max() + gy + 1)), slice(max(0, xs.min() - gx), min(w, xs.max() + gx + 1))


def measure(size=(200, 150), path_spp=4096, photon_spp=16, photons=None) -> dict:
    extra = {"photons": photons} if photons else {}
    direct, t_direct = render(size, integrator="path", spp=path_spp, max_depth=2)
    photon, t_photon = render(size, integrator="photon", spp=photon_spp, **extra)
    path, t_path = render(size, integrator="path", spp=path_spp)
    region = caustic_region(photon - direct)
    e_photon = float((photon - direct)[region].sum())
    e_path = float((path - direct)[region].sum())
    return {"region": region, "photon": e_photon, "path": e_path, "ratio": e_photon / e_path,
            "seconds": {"direct": t_direct, "photon": t_photon, "path": t_path}}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", default="200x150")
    ap.add_argument("--path-spp", type=int, default=4096)
    ap.add_argument("--photon-spp", type=int, default=16)
    ap.add_argument("--photons", type=int, default=None, help="default: the scene's")
    a = ap.parse_args()
    w, h = (int(v) for v in a.size.lower().split("x"))
    m = measure((w, h), a.path_spp, a.photon_spp, a.photons)
    ry, rx = m["region"]
    print(f"caustics.lua {w}x{h}: region rows {ry.start}-{ry.stop}, columns {rx.start}-{rx.stop}")
    print(f"  caustic energy, path tracer ({a.path_spp} spp):   {m['path']:.3f}   ({m['seconds']['path']:.1f} s)")
    print(f"  caustic energy, photon map ({a.photon_spp} spp):     {m['photon']:.3f}   ({m['seconds']['photon']:.1f} s)")
    print(f"  ratio photon / path {m['ratio']:.4f}  (goal within 5%: {'PASS' if abs(m['ratio'] - 1) <= 0.05 else 'FAIL'})")


if __name__ == "__main__":
    main()
