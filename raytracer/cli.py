"""The `rt` command: rt SCENE.lua... [-o OUT] [--size WxH] [render options] [--threads N]
[--bounds] [--asset-path DIR] [--frames A-B] [--fps F] [--quiet], and the subcommands
`rt batch`, `rt diff`, `rt info` (their own modules); docs/cli.md lists every flag. Each
render option has the name of a field of gr.render's options table and overrides it.

Exit status: 0 done, 2 bad input (one line `path:line: message` on stderr, no output
file), 130 interrupted (the passes finished so far are written)."""
from __future__ import annotations

import argparse
import functools
import re
import sys
from pathlib import Path

from raytracer import __version__
from raytracer.errors import RtError

EXIT_BAD_INPUT = 2
EXIT_INTERRUPTED = 130


def _size(text: str) -> tuple[int, int]:
    m = re.fullmatch(r"\s*(\d+)\s*[xX]\s*(\d+)\s*", text)
    if not m or int(m.group(1)) < 1 or int(m.group(2)) < 1:
        raise argparse.ArgumentTypeError(f"expected WIDTHxHEIGHT with both at least 1, like 512x384, got '{text}'")
    return int(m.group(1)), int(m.group(2))


def _positive(text: str) -> int:
    if not re.fullmatch(r"\d+", text.strip()) or int(text) < 1:
        raise argparse.ArgumentTypeError(f"expected a whole number >= 1, got '{text}'")
    return int(text)


def _natural(text: str) -> int:
    if not re.fullmatch(r"\d+", text.strip()):
        raise argparse.ArgumentTypeError(f"expected a whole number >= 0, got '{text}'")
    return int(text)


def _background(text: str):
    if text.lower().endswith((".exr", ".png", ".jpg", ".jpeg")):
        return text   # an environment image
    parts = text.split(":")
    try:
        colours = [tuple(float(x) for x in part.split(",")) for part in parts]
    except ValueError:
        colours = []
    if len(colours) not in (1, 2) or any(len(c) != 3 for c in colours):
        raise argparse.ArgumentTypeError(f"expected R,G,B, R,G,B:R,G,B (top:bottom) or an image path "
                                         f"(.exr, .png, .jpg), got '{text}'")
    return (colours[0], colours[-1])


def _number(text: str) -> float:
    try:
        x = float(text)
    except ValueError:
        x = float("nan")
    if x != x or x in (float("inf"), float("-inf")):
        raise argparse.ArgumentTypeError(f"expected a number, got '{text}'")
    return x


def _at_least(low: float, strict: bool):
    def check(text: str) -> float:
        x = _number(text)
        if x < low or (strict and x == low):
            raise argparse.ArgumentTypeError(f"expected a number {'>' if strict else '>='} {low:g}, got '{text}'")
        return x
    return check


def _fov(text: str) -> float:
    x = _number(text)
    if not 0 < x <= 360:
        raise argparse.ArgumentTypeError(f"expected degrees above 0 and at most 360, got '{text}'")
    return x


def _filter(text: str):
    from raytracer.sampling.filters import parse_filter
    try:
        return parse_filter(text)
    except ValueError as e:
        raise argparse.ArgumentTypeError(str(e)) from None


def _choice(choices):
    def check(text: str) -> str:
        if text not in choices:
            from raytracer.lua.values import did_you_mean
            raise argparse.ArgumentTypeError(f"expected one of {', '.join(choices)}, got '{text}'"
                                             f"{did_you_mean(text, choices)}")
        return text
    return check


def _shutter(text: str) -> tuple[float, float]:
    parts = text.split(",")
    try:
        t = tuple(float(x) for x in parts)
    except ValueError:
        t = ()
    if len(t) != 2 or t[1] < t[0]:
        raise argparse.ArgumentTypeError(f"expected OPEN,CLOSE with CLOSE >= OPEN, like 0,1, got '{text}'")
    return t


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="rt", description="Render a Lua scene script (the CS488 gr API).")
    p.add_argument("scene", nargs="+", help="the scene script(s) (.lua); globs like 'scenes/*.lua' are expanded")
    p.add_argument("-o", "--output", metavar="OUT",
                   help="output file (.png or .exr) instead of the name the script gives; with several "
                        "gr.render calls, OUT-1.png, OUT-2.png, ... (or OUT with %%d filled in)")
    p.add_argument("--size", type=_size, metavar="WxH", help="image size instead of the script's")
    p.add_argument("--spp", type=_positive, metavar="N",
                   help="samples per pixel (the most, with --noise-threshold); default 1, the pixel centre")
    p.add_argument("--threads", type=_natural, default=0, metavar="N", help="worker threads (default: every core)")
    p.add_argument("--seed", type=_natural, metavar="N", help="random seed for the jitter (default 0)")
    p.add_argument("--max-depth", type=_natural, metavar="N",
                   help="whitted: mirror bounces at most (default 5); path, photon: the longest path in "
                        "segments from the camera, 2 = direct light only (default 16)")
    p.add_argument("--background", type=_background, metavar="R,G,B[:R,G,B]|IMAGE",
                   help="background colour, top:bottom of a vertical gradient (linear RGB), or a "
                        "latitude-longitude environment image (.exr, .png, .jpg)")
    # The render-options table of gr.render (docs/gr-api.md); each flag overrides its field.
    from raytracer.lua.render_options import INTEGRATORS, TONEMAPS
    from raytracer.sampling.samplers import SAMPLERS
    from raytracer.scene.job import LENS_TYPES
    p.add_argument("--sampler", type=_choice(tuple(SAMPLERS)), metavar="NAME",
                   help="sobol (default: Owen-scrambled Sobol) or stratified (jittered strata)")
    p.add_argument("--filter", type=_filter, metavar="NAME[:RADIUS]",
                   help="reconstruction filter: box (default, radius 0.5), tent (1), gaussian (1.5), "
                        "mitchell (2); radius in pixels")
    p.add_argument("--tonemap", type=_choice(TONEMAPS), metavar="NAME",
                   help="PNG tone curve: clamp (default, classic), srgb or filmic")
    p.add_argument("--exposure", type=_number, metavar="STOPS", help="scale the PNG by 2^STOPS first (default 0)")
    p.add_argument("--lens", type=_choice(tuple(LENS_TYPES)), metavar="TYPE",
                   help="camera: pinhole (default), thin, ortho, fisheye or panorama")
    p.add_argument("--aperture", type=_at_least(0, False), metavar="D",
                   help="thin lens: lens diameter in scene units (default 0, a pinhole)")
    p.add_argument("--focal-distance", type=_at_least(0, True), metavar="D",
                   help="thin lens: distance of the sharp plane; ortho: where the view is as wide as "
                        "the pinhole's (default: the length of the view vector)")
    p.add_argument("--fov", type=_fov, metavar="DEGREES",
                   help="fisheye: field of view across the image circle (default 180)")
    p.add_argument("--shutter", type=_shutter, metavar="OPEN,CLOSE", help="shutter interval (default 0,0)")
    p.add_argument("--integrator", type=_choice(INTEGRATORS), metavar="NAME",
                   help="whitted (default: recursive ray tracing, the classic look), path (physically based "
                        "path tracing) or photon (direct light, mirrors and glass, caustics from a photon map)")
    p.add_argument("--photons", type=_positive, metavar="N",
                   help="photon mapping: photons emitted for the caustic map (default 200000)")
    p.add_argument("--photon-k", type=_positive, metavar="K",
                   help="photon mapping: nearest photons in each caustic estimate (default 50)")
    p.add_argument("--min-spp", type=_positive, metavar="N",
                   help="adaptive sampling: samples every pixel takes first (default 16)")
    p.add_argument("--noise-threshold", type=_at_least(0, False), metavar="X",
                   help="adaptive sampling: a pixel stops when the standard error of its brightness is "
                        "below X times that brightness (default 0: off)")
    p.add_argument("--preview", metavar="PATH", help="rewrite this image with the passes done so far")
    p.add_argument("--preview-every", type=_at_least(0, True), default=10.0, metavar="SECONDS",
                   help="seconds between preview rewrites (default 10)")
    p.add_argument("--bounds", action="store_true", help="draw each mesh as its bounding box")
    p.add_argument("--asset-path", action="append", metavar="DIR", default=[],
                   help="also look for meshes here (repeatable; $RT_ASSET_PATH too)")
    p.add_argument("--frames", metavar="A-B", help="render frames A..B of an animation (the script reads frame, "
                   "time, frames); -o OUT_%%04d.png numbers the files")
    p.add_argument("--fps", type=float, default=24.0, metavar="F",
                   help="frames per second: the script's time is (frame - 1) / F seconds (default 24)")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress bar and no closing line")
    p.add_argument("--version", action="version", version=f"rt {__version__}")
    return p


def output_names(override: str | None, script_names: list[str]) -> list[str]:
    """The file each gr.render call writes, given -o."""
    if override is None:
        return script_names
    if len(script_names) == 1:
        return [override.replace("%d", "1") if "%d" in override else override]
    if "%d" in override:
        return [override.replace("%d", str(i)) for i in range(1, len(script_names) + 1)]
    p = Path(override)
    return [str(p.with_name(f"{p.stem}-{i}{p.suffix}")) for i in range(1, len(script_names) + 1)]


class _Progress:
    """A tqdm bar on stderr counting finished rows; it appears only for renders that take
    longer than a second, and is erased when done. Called with the rows done so far."""

    def __init__(self, rows: int, label: str, enabled: bool):
        self.bar = None
        self.done = 0
        if enabled:
            from tqdm import tqdm
            self.bar = tqdm(total=rows, unit="row", delay=1.0, leave=False, file=sys.stderr, desc=label,
                            dynamic_ncols=True)

    def __call__(self, rows: int) -> None:
        if self.bar is not None:
            self.bar.update(rows - self.done)
        self.done = rows

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        if self.bar is not None:
            self.bar.close()


# `rt WORD ...` with one of these words runs a subcommand. A scene file with such a name
# is rendered as `rt ./batch`.
SUBCOMMANDS = {"batch": ("raytracer.batch.command", "main"),
               "diff": ("raytracer.regress.command", "main"),
               "info": ("raytracer.imageio.metadata", "info_main")}


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv and argv[0] in SUBCOMMANDS:
        import importlib
        module, fn = SUBCOMMANDS[argv[0]]
        run = functools.partial(getattr(importlib.import_module(module), fn), argv[1:])
    else:
        run = functools.partial(_run, parser().parse_args(argv))
    try:
        return run()
    except RtError as e:
        print(str(e).replace("\n", " "), file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print("rt: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED


def scene_files(patterns: list[str]) -> list[str]:
    """The scene arguments with globs expanded (sorted); a name that exists is taken as it is."""
    import glob
    out = []
    for pat in patterns:
        if Path(pat).exists() or not glob.has_magic(pat):
            out.append(pat)
            continue
        hits = sorted(glob.glob(pat, recursive=True))
        if not hits:
            raise RtError(f"{pat}: no scene file matches")
        out += hits
    return out


def _run(args) -> int:
    from raytracer.animation import parse_frames
    from raytracer.driver import RenderSettings

    if args.output and not args.output.lower().endswith((".png", ".exr")):
        raise RtError(f"-o: a file name ending in .png or .exr expected, got '{args.output}'")
    scenes = scene_files(args.scene)
    for scene in scenes:
        if not Path(scene).is_file():
            raise RtError(f"{scene}: no such scene file")
    if len(scenes) > 1 and args.output and "{scene}" not in args.output:
        raise RtError(f"-o: with {len(scenes)} scenes the name must contain {{scene}} (the scene's "
                      f"file name without .lua), like 'out/{{scene}}.png', got '{args.output}'")
    frames = parse_frames(args.frames) if args.frames else None
    if args.fps <= 0:
        raise RtError(f"--fps: a number above 0 expected, got {args.fps:g}")
    if args.preview:
        from raytracer.imageio.write import check_writable
        if not args.preview.lower().endswith((".png", ".exr")):
            raise RtError(f"--preview: a file name ending in .png or .exr expected, got '{args.preview}'")
        check_writable(args.preview)
    w, h = args.size or (None, None)
    lens = {k: v for k, v in (("type", args.lens), ("aperture", args.aperture),
                              ("focal_distance", args.focal_distance), ("fov", args.fov)) if v is not None}
    settings = RenderSettings(width=w, height=h, spp=args.spp, seed=args.seed, max_depth=args.max_depth,
                              background=args.background, threads=args.threads, sampler=args.sampler,
                              filter=args.filter, lens=lens, shutter=args.shutter, integrator=args.integrator,
                              min_spp=args.min_spp, noise_threshold=args.noise_threshold,
                              preview_every=args.preview_every, tonemap=args.tonemap, exposure=args.exposure,
                              photons=args.photons, photon_k=args.photon_k)
    for scene in scenes:
        output = args.output.replace("{scene}", Path(scene).stem) if args.output else None
        status = _render_scene(args, scene, output, frames, settings)
        if status:
            return status
    return 0


def _render_scene(args, scene: str, output: str | None, frames: list[int] | None, settings) -> int:
    """Every frame (one, without --frames) of one scene; the meshes are parsed once, and
    each frame's files are written while the next one renders."""
    from raytracer.animation import FrameWriter
    from raytracer.batch.hashing import RecordingAssetCache
    from raytracer.scene.assets import asset_search_path

    assets = RecordingAssetCache(asset_search_path(args.asset_path))
    with FrameWriter(background=bool(frames) and len(frames) > 1) as writer:
        for frame in frames or [1]:
            status = _render_frame(args, scene, output, frames, frame, assets, settings, writer)
            if status:
                return status
    return 0


def _render_frame(args, scene, output, frames, frame, assets, settings, writer) -> int:
    import dataclasses
    import time

    from raytracer.animation import frame_output
    from raytracer.api import load, provenance_for
    from raytracer.driver import render_job, tone_for
    from raytracer.imageio.write import check_writable, write_image

    loaded = load(scene, bounds=args.bounds, assets=assets, frame=frame,
                  frames=len(frames) if frames else 1, fps=args.fps)
    script_names = [j.output for j in loaded]
    if frames:
        pattern = output
        if pattern is None:
            script_names = [frame_output(n, frame, True) for n in script_names]
        elif len(frames) > 1 and "%" not in pattern:
            raise RtError(f"-o: with --frames the name needs the frame number as %d or %04d, "
                          f"like 'out_%04d.png', got '{pattern}'")
        else:
            pattern = frame_output(pattern, frame, True)
        names = output_names(pattern, script_names)
    else:
        names = output_names(output, script_names)
    for job, name in zip(loaded, names):
        try:
            check_writable(name)
        except RtError as e:
            if output:
                raise
            raise RtError(f"gr.render: {e.message}", job.where.path, job.where.line) from None
    for index, (job, name) in enumerate(zip(loaded, names)):
        t0 = time.perf_counter()
        # EXR files get the AOV layers; PNGs the tone curve.
        job_settings = dataclasses.replace(settings, aovs=name.lower().endswith(".exr"))
        tone = tone_for(job, job_settings)

        def preview(result, tone=tone):
            write_image(args.preview, result.image, layers=result.layers, **tone)

        with _Progress(settings.height or job.height, Path(name).name, enabled=not args.quiet) as progress:
            result = render_job(job, job_settings, progress, preview=preview if args.preview else None)
        meta = provenance_for(loaded, index, job_settings, result, time.perf_counter() - t0)
        if not result.complete:
            writer.wait()
            if result.passes_done == 0:
                print(f"rt: interrupted before the first pass of {name} was finished; nothing written",
                      file=sys.stderr)
                return EXIT_INTERRUPTED
            write_image(name, result.image, layers=result.layers, metadata=meta, **tone)
            print(f"rt: interrupted after pass {result.passes_done} of {result.passes_total} "
                  f"({result.spp_done} of {result.spp} samples per pixel); wrote what was finished to {name}",
                  file=sys.stderr)
            return EXIT_INTERRUPTED

        def closing_line(name=name, result=result, t0=t0):
            if not args.quiet:
                secs = time.perf_counter() - t0
                mrays = result.ray_count / 1e6
                taken = float(result.layers["samples"].mean()) if "samples" in result.layers else result.spp
                spp = f"{result.spp} spp" if taken == result.spp else f"{result.spp} spp at most, {taken:.1f} on average"
                print(f"{name}: {result.width}x{result.height}, {spp}, {mrays:.2f} M rays, "
                      f"{secs:.2f} s, {mrays / max(secs, 1e-9):.1f} Mrays/s")
        writer.write(name, result.image, meta, closing_line, layers=result.layers, **tone)
    return 0


if __name__ == "__main__":
    sys.exit(main())
