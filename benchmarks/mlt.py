#!/usr/bin/env python3
"""MLT (integrator='mlt') against Mitsuba 3 on Mitsuba's Cornell box: prints figures, asserts nothing.

    python3 benchmarks/mlt.py agree [--spp 1024] [--filter box]    rt's MLT against the cached Mitsuba reference

--spp is mutations per pixel. The scene, size (512x512), max_depth (8) and reference are
benchmarks/cornell.py's (the most spp found in benchmarks/out/, made by `cornell.py ref`);
the goals are issue 16's for MLT: each channel mean within 1% of Mitsuba's, 4x4 block-mean
RMSE under 3% of its mean. rt renders in a child process (benchmarks/bdpt.py's `_rt`) with
integrator='mlt' over the scene's 'path'. `agree` writes docs/images/cornell_mlt.png (the
same sRGB curve as cornell_rt.png).
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
import bdpt  # noqa: E402  (its child renders any integrator)
import cornell  # noqa: E402  (the Cornell benchmark's helpers, reference and goals)

BLOCK_GOAL = 0.03   # MLT's: its noise is correlated over neighbouring pixels


def cmd_agree(a) -> None:
    ref_file, ref_spp = cornell.find_ref(cornell.DEPTH, a.filter)
    ref = cornell.load_exr(ref_file)
    cornell.OUT.mkdir(exist_ok=True)
    tag = "_box" if a.filter == "box" else ""
    out = cornell.OUT / f"mlt_{a.spp}mpp{tag}.exr"
    if out.is_file() and not a.fresh:
        info = json.loads(out.with_suffix(".json").read_text())
    else:
        info = bdpt.render("mlt", a.spp, out, 0, "box:0.5" if a.filter == "box" else "")
        out.with_suffix(".json").write_text(json.dumps(info))
    img = cornell.load_exr(out)
    cornell.check_orientation(img, "rt mlt")
    print(f"Cornell box {cornell.W}x{cornell.H}, max_depth {cornell.DEPTH}: rt MLT at {a.spp} mutations a pixel "
          f"({info['render_s']:.0f} s) against Mitsuba 3 at {ref_spp} spp ({ref_file.relative_to(cornell.REPO)})")
    cornell.BLOCK_GOAL = BLOCK_GOAL
    print(f"  pixel filter: {'a box of radius 0.5 in both' if a.filter == 'box' else 'each its own Gaussian'}")
    cornell.agreement("mlt", img, ref)
    if not a.no_images:
        cornell.IMAGES.mkdir(parents=True, exist_ok=True)
        cornell.write_png(cornell.IMAGES / f"cornell_mlt{tag}.png", img)
        print(f"  wrote docs/images/cornell_mlt{tag}.png")


def main(argv=None) -> None:
    argv = sys.argv[1:] if argv is None else argv
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="cmd", required=True)
    g = sub.add_parser("agree")
    g.add_argument("--spp", type=int, default=1024, help="mutations per pixel")
    g.add_argument("--fresh", action="store_true", help="render again even if the image is cached")
    g.add_argument("--no-images", action="store_true")
    g.add_argument("--filter", choices=("gaussian", "box"), default="gaussian",
                   help="box: rt's box:0.5 against `cornell.py ref --filter box` (the light's outline drawn alike)")
    a = p.parse_args(argv)
    {"agree": cmd_agree}[a.cmd](a)


if __name__ == "__main__":
    main()
