#!/usr/bin/env python3
"""Where BDPT wins (issue 16 item 5a): prints figures, asserts nothing.

    python3 benchmarks/bdpt_wins.py ref [--spp 2048]       the converged reference (cached)
    python3 benchmarks/bdpt_wins.py compare [--cpu 30]     path and BDPT at equal CPU time

The scene is scenes/cornell_lamp.lua: the Cornell box lit only by a lamp that faces the
ceiling, so all light reaches the room through the ceiling's bright patch. At 256x256,
max_depth 8, its Gaussian filter.

- ref: BDPT at --spp (seed 7) into benchmarks/out/lamp_ref_SPP.exr with a .json of its
  time; an existing file is reused, `compare` takes the one of the most spp. (BDPT is
  unbiased, as the path tracer is; `compare` also prints both renders' means against the
  reference's, where a bias would show.)
- compare: first each integrator at a few spp, for its CPU seconds per spp; then each at the
  spp that fills --cpu CPU seconds (seed 0), and its RMSE against the reference (linear
  radiance, over every pixel and channel, relative to the reference's mean). Goal: BDPT's
  RMSE <= 0.6x the path tracer's. CPU time (user + system of the render, both threads) is
  the measure because this machine is shared: wall time there says more about the others'
  work than about rt's. Writes docs/images/lamp_path.png and lamp_bdpt.png (the equal-time
  renders) and lamp_ref.png.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
import child  # noqa: E402  (benchmarks/child.py: the render in a child process)
import cornell  # noqa: E402  (load_exr, rmse, write_png, OUT, IMAGES)

SCENE = cornell.REPO / "scenes" / "cornell_lamp.lua"
W = H = 256
DEPTH = 8
GOAL = 0.6  # BDPT's RMSE over the path tracer's, at equal CPU time


def render(integrator: str, spp: int, out: Path, seed: int) -> dict:
    """One render in a fresh process: its render seconds (wall and CPU) and rays."""
    return child.run(__file__, "_rt", integrator, spp, out, seed)


def _rt_child(integrator: str, spp: str, out: str, seed: str) -> None:
    child.render_rt(SCENE, out, int(spp), cpu_key="render_cpu_s", width=W, height=H, seed=int(seed),
                    max_depth=DEPTH, integrator=integrator)


def ref_path(spp: int) -> Path:
    return cornell.OUT / f"lamp_ref_{spp}.exr"


def find_ref() -> tuple[Path, int]:
    refs = sorted(cornell.OUT.glob("lamp_ref_*.exr"), key=lambda p: int(p.stem.rsplit("_", 1)[1]))
    if not refs:
        sys.exit("no reference yet: run `python3 benchmarks/bdpt_wins.py ref` first")
    return refs[-1], int(refs[-1].stem.rsplit("_", 1)[1])


def cmd_ref(a) -> None:
    out = ref_path(a.spp)
    if out.is_file():
        print(f"reusing {out.relative_to(cornell.REPO)}")
        return
    cornell.OUT.mkdir(exist_ok=True)
    info = render("bdpt", a.spp, out, 7)
    out.with_suffix(".json").write_text(json.dumps(info))
    print(f"wrote {out.relative_to(cornell.REPO)}: BDPT {a.spp} spp, {info['render_cpu_s']:.0f} CPU s")


def cmd_compare(a) -> None:
    ref_file, ref_spp = find_ref()
    ref = cornell.load_exr(ref_file)
    scale = float(ref.mean())
    cornell.OUT.mkdir(exist_ok=True)
    print(f"{SCENE.relative_to(cornell.REPO)} {W}x{H}, max_depth {DEPTH}; reference: BDPT at {ref_spp} spp "
          f"({ref_file.relative_to(cornell.REPO)}), mean {scale:.4f}")
    # CPU seconds per spp, from a short render of each (the smaller of two, against noise)
    per = {}
    for name in ("path", "bdpt"):
        runs = [render(name, a.probe_spp, cornell.OUT / f"lamp_probe_{name}.exr", r) for r in range(2)]
        per[name] = min(r["render_cpu_s"] for r in runs) / a.probe_spp
    print(f"CPU seconds per spp: path {per['path']:.3f}, bdpt {per['bdpt']:.3f} "
          f"(bdpt / path {per['bdpt'] / per['path']:.2f})")
    print(f"{'':6} {'spp':>6} {'CPU s':>7} {'wall s':>7} {'mean/ref':>9} {'RMSE':>8}")
    err = {}
    for name in ("path", "bdpt"):
        spp = max(1, round(a.cpu / per[name]))
        out = cornell.OUT / f"lamp_{name}.exr"
        info = render(name, spp, out, 0)
        img = cornell.load_exr(out)
        err[name] = cornell.rmse(img, ref) / scale
        print(f"{name:6} {spp:6d} {info['render_cpu_s']:7.1f} {info['render_s']:7.1f} "
              f"{img.mean() / scale:9.4f} {err[name]:8.4f}")
        if not a.no_images:
            cornell.IMAGES.mkdir(parents=True, exist_ok=True)
            cornell.write_png(cornell.IMAGES / f"lamp_{name}.png", img.astype(np.float32))
    ratio = err["bdpt"] / err["path"]
    print(f"BDPT's RMSE / the path tracer's at equal CPU time: {ratio:.2f} (goal <= {GOAL}) "
          f"{'PASS' if ratio <= GOAL else 'FAIL'}")
    if not a.no_images:
        cornell.write_png(cornell.IMAGES / "lamp_ref.png", ref.astype(np.float32))
        print("  wrote docs/images/lamp_path.png, lamp_bdpt.png, lamp_ref.png")


def main(argv=None) -> None:
    argv = sys.argv[1:] if argv is None else argv
    if argv and argv[0] == "_rt":
        return _rt_child(*argv[1:])
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("ref")
    r.add_argument("--spp", type=int, default=2048)
    c = sub.add_parser("compare")
    c.add_argument("--cpu", type=float, default=30.0, help="CPU seconds each integrator gets")
    c.add_argument("--probe-spp", type=int, default=8)
    c.add_argument("--no-images", action="store_true")
    a = p.parse_args(argv)
    {"ref": cmd_ref, "compare": cmd_compare}[a.cmd](a)


if __name__ == "__main__":
    main()
