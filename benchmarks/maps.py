#!/usr/bin/env python3
"""Photon map and environment sampling benchmark: prints figures, asserts nothing.

    python3 benchmarks/maps.py [--runs N] [--threads T]

1. PhotonMap (ext/integrators/photon_map.{h,cpp}) through _core.testing.photon_knn: kd-tree build
   time for n photons on a noisy floor plus a box of volume-like photons, then 100,000
   k = 50 queries within a radius that holds ~50 photons, per second; against the same
   queries by numpy brute force on a sample of them (what the tree saves).
2. EnvironmentSampler (ext/lights/environment_sampling.h) through _core.testing.environment_sample:
   build time of the distribution for a 2048x1024 image, and samples per second.
Each figure is the median of --runs (default 3).
"""
from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))


def median_time(fn, runs):
    times = []
    for _ in range(runs):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--threads", type=int, default=0)
    args = ap.parse_args()
    from raytracer import _core

    rng = np.random.default_rng(0)
    print(f"# python3 benchmarks/maps.py --runs {args.runs} --threads {args.threads}")
    for n in (100_000, 1_000_000):
        floor = np.column_stack([rng.uniform(-5, 5, n // 2), np.zeros(n // 2), rng.uniform(-5, 5, n // 2)])
        box = rng.uniform(-5, 5, (n - n // 2, 3))
        pts = np.concatenate([floor, box])
        q = np.column_stack([rng.uniform(-5, 5, 100_000), np.zeros(100_000), rng.uniform(-5, 5, 100_000)])
        radius = float(np.sqrt(50 / (np.pi * (n / 2) / 100)))  # ~50 floor photons in the disc
        build = median_time(lambda: _core.testing.photon_knn(pts, q[:1], 1, 0.0, threads=args.threads), args.runs)
        both = median_time(lambda: _core.testing.photon_knn(pts, q, 50, radius, threads=args.threads), args.runs)
        sub = q[:200]
        t0 = time.perf_counter()
        for x in sub:
            d2 = ((pts - x) ** 2).sum(axis=1)
            np.sort(d2[d2 <= radius * radius])[:50]
        brute = (time.perf_counter() - t0) / len(sub)
        print(f"photon map n={n:>9,}: build {build * 1e3:7.1f} ms; 100,000 k=50 queries "
              f"{100_000 / max(both - build, 1e-9) / 1e6:6.2f} M/s; numpy brute force {1 / brute:8.0f} queries/s")

    env = (rng.random((1024, 2048, 3)) ** 8).astype(np.float32)
    u = rng.random((1_000_000, 2))
    build = median_time(lambda: _core.testing.environment_sample(env, u[:1]), args.runs)
    both = median_time(lambda: _core.testing.environment_sample(env, u), args.runs)
    print(f"environment 2048x1024: distribution build {build * 1e3:.1f} ms; "
          f"{1.0 / max(both - build, 1e-9):.1f} M samples/s (one thread)")


if __name__ == "__main__":
    main()
