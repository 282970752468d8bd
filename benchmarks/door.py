#!/usr/bin/env python3
"""Where MLT wins (issue 16 item 5b): benchmarks/door.lua, a room lit through a narrow slit,
rendered by the path tracer, BDPT and MLT in equal CPU time; prints figures, asserts nothing.

    python3 benchmarks/door.py ref [--spp 1024]        the converged image (BDPT, cached)
    python3 benchmarks/door.py compare [--seconds 60]  RMSE against it at equal CPU time

`ref` renders BDPT at --spp (seed 99) into benchmarks/out/door_ref_SPP.exr. `compare` first
times each integrator at a few samples (mutations) a pixel, then renders each at the spp
that fills --seconds of CPU time (seed 0; every renderer in its own child process, as
cornell.py), and prints its RMSE over the reference's mean and the ratio to MLT's.
Goal: MLT's RMSE at most 0.6 times the path tracer's and BDPT's.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
import child  # noqa: E402  (benchmarks/child.py: the render in a child process)
import cornell  # noqa: E402  (load_exr, write_png)

SCENE = HERE / "door.lua"
OUT = HERE / "out"
INTEGRATORS = ("path", "bdpt", "mlt")
PROBE_SPP = {"path": 32, "bdpt": 8, "mlt": 8}
GOAL = 0.6


def render(integrator: str, spp: int, out: Path, seed: int) -> dict:
    return child.run(__file__, "_rt", integrator, spp, out, seed)


def _rt_child(integrator: str, spp: str, out: str, seed: str) -> None:
    child.render_rt(SCENE, out, int(spp), seed=int(seed), integrator=integrator)


def find_ref() -> Path:
    refs = sorted(OUT.glob("door_ref_*.exr"), key=lambda p: int(p.stem.split("_")[-1]))
    if not refs:
        sys.exit("no reference: run `python3 benchmarks/door.py ref` first")
    return refs[-1]


def cmd_ref(a) -> None:
    OUT.mkdir(exist_ok=True)
    out = OUT / f"door_ref_{a.spp}.exr"
    if out.is_file():
        print(f"{out} exists")
        return
    info = render("bdpt", a.spp, out, 99)
    print(f"BDPT reference at {a.spp} spp: {info['render_s']:.0f} s ({info['cpu_s']:.0f} CPU s) -> {out}")


def cmd_compare(a) -> None:
    ref_file = find_ref()
    ref = cornell.load_exr(ref_file)
    OUT.mkdir(exist_ok=True)
    errors, spps, infos = {}, {}, {}
    for name in INTEGRATORS:
        # Two probes, at n and 3n samples a pixel: CPU time = fixed + slope * spp (MLT's
        # bootstrap is a fixed cost that one short probe would take for a per-sample one).
        n = PROBE_SPP[name]
        c1 = render(name, n, OUT / f"door_probe_{name}.exr", 0)["cpu_s"]
        c3 = render(name, 3 * n, OUT / f"door_probe_{name}.exr", 0)["cpu_s"]
        slope = max((c3 - c1) / (2 * n), 1e-9)
        fixed = max(0.0, c1 - slope * n)
        spps[name] = max(1, round((a.seconds - fixed) / slope))
        infos[name] = info = render(name, spps[name], OUT / f"door_{name}.exr", 0)
        img = cornell.load_exr(OUT / f"door_{name}.exr")
        errors[name] = float(np.sqrt(np.mean((img - ref) ** 2)) / ref.mean())
        cornell.write_png(OUT / f"door_{name}.png", img)
        print(f"  {name:5} {spps[name]:6d} spp  {info['cpu_s']:7.1f} CPU s  {info['render_s']:7.1f} s  "
              f"RMSE/mean {errors[name]:.4f}", flush=True)
    print(f"door scene 160x120 against {ref_file.relative_to(cornell.REPO)}, about {a.seconds:g} CPU s each:")
    for name in ("path", "bdpt"):
        r = errors["mlt"] / errors[name]
        print(f"  mlt / {name} RMSE: {r:.3f}  {'PASS' if r <= GOAL else 'FAIL'} (goal <= {GOAL})")


def main(argv=None) -> None:
    argv = sys.argv[1:] if argv is None else argv
    if argv and argv[0] == "_rt":
        return _rt_child(*argv[1:])
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("ref")
    r.add_argument("--spp", type=int, default=1024)
    c = sub.add_parser("compare")
    c.add_argument("--seconds", type=float, default=60.0)
    a = p.parse_args(argv)
    {"ref": cmd_ref, "compare": cmd_compare}[a.cmd](a)


if __name__ == "__main__":
    main()
