"""`rt diff REF OUT [--flip T] [--heatmap PATH]`: exit 0 when the mean FLIP error is at
most T, 1 when it is over, 2 for bad input (a missing or unreadable file, different sizes)."""
from __future__ import annotations

import argparse
import sys

from raytracer.errors import RtError
from raytracer.regress.metrics import compare

DEFAULT_FLIP = 0.02   # the threshold of the project's own reference tests (tests/refs/README.md)
EXIT_OVER = 1


def _threshold(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        v = -1.0
    if not 0.0 <= v <= 1.0:
        raise argparse.ArgumentTypeError(f"expected a number from 0 to 1, got '{text}'")
    return v


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="rt diff", description="Compare an image with its reference: mean FLIP, "
                                "RMSE, PSNR and the worst pixel; exit 1 when FLIP is over the threshold.")
    p.add_argument("reference", metavar="REF", help="the reference image (.png or .exr)")
    p.add_argument("image", metavar="OUT", help="the image to check (.png or .exr)")
    p.add_argument("--flip", type=_threshold, default=DEFAULT_FLIP, metavar="T",
                   help=f"largest mean FLIP error that passes (default {DEFAULT_FLIP})")
    p.add_argument("--heatmap", metavar="PATH", help="write the FLIP error map here as a PNG heat map")
    p.add_argument("-q", "--quiet", action="store_true", help="print nothing; only the exit status tells")
    return p


def main(argv: list[str]) -> int:
    args = parser().parse_args(argv)
    if args.heatmap and not args.heatmap.lower().endswith(".png"):
        raise RtError(f"--heatmap: a file name ending in .png expected, got '{args.heatmap}'")
    d = compare(args.reference, args.image, heatmap=args.heatmap)
    over = d.flip > args.flip
    if not args.quiet:
        for line in d.lines():
            print(line)
        if args.heatmap:
            print(f"heatmap {args.heatmap}")
        print(f"{'FAIL' if over else 'ok'}: mean FLIP {d.flip:.5f} {'>' if over else '<='} {args.flip}")
    return EXIT_OVER if over else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
