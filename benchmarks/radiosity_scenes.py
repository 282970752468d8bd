#!/usr/bin/env python3
"""Radiosity on every bundled scene (scenes/*.lua): prints, a scene a line, the solve's
seconds, its patches and elements, the image's mean, and the surfaces it did not mesh
(gathered where seen, docs/integrators.md "Radiosity"). Asserts nothing.

    python3 benchmarks/radiosity_scenes.py [SCENE.lua ...] [--size 48] [--spp 16]

Each scene's first render at --size x --size, integrator='radiosity', seed 5. The solve is
the figure to read: before the patch budget, a finely tessellated mesh made it take minutes
(docs/benchmarks.md).
"""
from __future__ import annotations

import argparse
import time
import warnings
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenes", nargs="*", help="scene files (default: every scenes/*.lua)")
    ap.add_argument("--size", type=int, default=48)
    ap.add_argument("--spp", type=int, default=16)
    a = ap.parse_args()
    from raytracer.api import load
    from raytracer.driver import RenderSettings, render_job

    scenes = [Path(s) for s in a.scenes] or sorted((REPO / "scenes").glob("*.lua"))
    print(f"{'scene':22} {'total s':>8} {'solve s':>8} {'patches':>8} {'elements':>8} {'mean':>7}  not meshed")
    for sc in scenes:
        job = load(sc)[0]
        t0 = time.perf_counter()
        with warnings.catch_warnings(record=True) as got:
            warnings.simplefilter("always")
            r = render_job(job, RenderSettings(width=a.size, height=a.size, spp=a.spp, integrator="radiosity",
                                               seed=5))
        said = " ".join(str(w.message) for w in got if "radiosity" in str(w.message))
        left = said.split("does not mesh (", 1)[1].split(":", 1)[0] if "does not mesh (" in said else ""
        p = r.prepass
        print(f"{sc.name:22} {time.perf_counter() - t0:8.2f} {p['seconds']:8.2f} {p['patches']:8} "
              f"{p['elements']:8} {r.image[..., :3].mean():7.4f}  {left}", flush=True)


if __name__ == "__main__":
    main()
