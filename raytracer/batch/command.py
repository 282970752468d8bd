"""`rt batch JOBS.toml [--report report.html] [--scheduler ADDRESS [--tiles N]] [--force]`.

Exit status: 0 done, 2 bad input (one line `file:line: message`), 130 interrupted (every
image finished before Ctrl-C is written and recorded; run the same command to resume)."""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from raytracer import options
from raytracer.batch.manifest import load_manifest
from raytracer.batch.runner import run_batch
from raytracer.distributed.client import check_address
from raytracer.errors import RtError
from raytracer.report import write_report


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="rt batch", description="Render the jobs of a TOML manifest, skipping "
                                "outputs that are up to date (same scene files, assets and settings).")
    p.add_argument("manifest", metavar="JOBS.toml", help="the manifest (docs/batch.md)")
    p.add_argument("--report", metavar="HTML", help="write a contact sheet of every output here")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="a Dask scheduler (tcp://host:8786): send the frames to its workers")
    p.add_argument("--tiles", type=options.positive, metavar="N",
                   help="with --scheduler: split each image into N row bands over the workers")
    p.add_argument("--force", action="store_true", help="render every job, up to date or not")
    p.add_argument("--threads", type=options.threads, default=0, metavar="N",
                   help="worker threads of a local render (default: every core; Dask workers use 1 each)")
    p.add_argument("--allow-read", action="append", metavar="DIR", default=[],
                   help="let the scenes read files in DIR too (repeatable; docs/cli.md)")
    p.add_argument("--allow-write", action="append", metavar="DIR", default=[],
                   help="let the scenes' own output names write in DIR too (repeatable)")
    p.add_argument("-q", "--quiet", action="store_true", help="print only errors")
    return p


def main(argv: list[str]) -> int:
    args = parser().parse_args(argv)
    if args.report and not args.report.lower().endswith((".html", ".htm")):
        raise RtError(f"--report: a file name ending in .html expected, got '{args.report}'")
    if args.report and Path(args.report).is_dir():
        raise RtError(f"--report: cannot write '{args.report}': it is a folder")
    if args.tiles and not args.scheduler:
        raise RtError("--tiles needs --scheduler (tiles are spread over Dask workers)")
    if args.scheduler:
        check_address(args.scheduler)
    manifest = load_manifest(args.manifest)
    say = (lambda _msg: None) if args.quiet else print
    try:
        summary = run_batch(manifest, force=args.force, scheduler=args.scheduler, tiles=args.tiles,
                            threads=args.threads, say=say, allow_read=args.allow_read,
                            allow_write=args.allow_write)
    except KeyboardInterrupt:
        print(f"rt batch: interrupted; the images finished so far are written. Run "
              f"'rt batch {args.manifest}' again to resume", file=sys.stderr)
        return 130
    say(f"rt batch: {summary.rendered_units} rendered, {summary.skipped_units} up to date, "
        f"{summary.seconds:.2f} s")
    if args.report:
        write_report(args.report, summary, title=f"rt batch {args.manifest}")
        say(f"report: {args.report}")
    return 0
