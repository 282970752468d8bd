"""The `rt` command: rt SCENE.lua... [-o OUT] [--size WxH] [render options] [--threads N]
[--bounds] [--asset-path DIR] [--frames A-B] [--fps F] [--quiet], and the subcommands
`rt batch`, `rt diff`, `rt info` (their own modules); docs/cli.md lists every flag. Each
render option has the name of a field of gr.render's options table and overrides it.

Exit status: 0 done, 2 bad input (one line `path:line: message` on stderr, no output
file), 130 interrupted (the passes finished so far are written)."""
from __future__ import annotations

import argparse
import dataclasses
import functools
import glob
import importlib
import os
import sys
import textwrap
import time
import warnings
from pathlib import Path

from raytracer import __version__, options, settings
from raytracer.errors import RtError, SceneWarning, printable

# The render stack (raytracer.api, driver, animation, imageio.write: numpy, lupa, about
# 0.2 s) is imported inside the functions that render, not here: `rt info` and `rt diff`
# start in this module too and need none of it. tqdm (0.09 s) only when a bar is shown.

EXIT_BAD_INPUT = 2
EXIT_INTERRUPTED = 130


# `rt WORD ...` with one of these words runs a subcommand. A scene file with such a name
# is rendered as `rt ./batch`. Each module is imported by name when its word is given, so
# `rt info` loads only what reading a file's metadata needs. The arguments and the line are
# what `rt --help` lists.
SUBCOMMANDS = {"batch": ("raytracer.batch.command", "main", "JOBS.toml",
                         "render a manifest of jobs; up-to-date ones are skipped"),
               "diff": ("raytracer.regress.command", "main", "REF OUT",
                        "compare an image with its reference (FLIP, RMSE, PSNR)"),
               "info": ("raytracer.imageio.metadata", "info_main", "IMAGE...",
                        "print how an image was made (its recorded provenance)"),
               "explain": ("raytracer.cli", "explain_main", "SCENE X Y",
                           "the ray tree of one pixel: rays, hits, shadow rays, each term's colour")}


def _description() -> str:
    calls = {word: f"rt {word} {args}" for word, (_, _, args, _) in SUBCOMMANDS.items()}
    width = max(map(len, calls.values()))
    lines = [f"  {calls[word]:<{width}}  {line}" for word, (_, _, _, line) in SUBCOMMANDS.items()]
    return ("Render Lua scene scripts (the CS488 gr API): one image per gr.render call.\n\n"
            "subcommands (rt WORD --help for their flags; docs/batch.md, docs/regression.md, docs/cli.md):\n"
            + "\n".join(lines))


def parser() -> argparse.ArgumentParser:
    # The description keeps its layout (the subcommand table); the flags' help is wrapped.
    p = argparse.ArgumentParser(prog="rt", description=_description(),
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("scene", nargs="+", help="the scene script(s) (.lua); globs like 'scenes/*.lua' are expanded")
    p.add_argument("-o", "--output", metavar="OUT",
                   help="output file (.png or .exr) instead of the name the script gives; with several "
                        "gr.render calls, OUT-1.png, OUT-2.png, ... (or OUT with %%d filled in)")
    p.add_argument("--size", type=options.size, metavar="WxH", help="image size instead of the script's")
    # The render settings (gr.render's options table, docs/gr-api.md; the core's schema,
    # raytracer/settings.py): each flag overrides its field, its text parsed and checked by
    # the schema's parser, its default the schema's.
    t = options.render_option_types()
    d = {flag: s.defaults for flag, s in settings.flags().items()}
    p.add_argument("--spp", type=t["spp"], metavar="N",
                   help=f"samples per pixel (the most, with --noise-threshold); default {d['spp']['whitted']}, "
                        "the pixel centre")
    p.add_argument("--threads", type=options.threads, default=0, metavar="N", help="worker threads (default: every core)")
    p.add_argument("--seed", type=t["seed"], metavar="N",
                   help=f"random seed for the jitter (default {d['seed']['whitted']})")
    p.add_argument("--max-depth", type=t["max_depth"], metavar="N",
                   help=f"whitted: mirror bounces at most (default {d['max_depth']['whitted']}); path, photon: the "
                        "longest path in segments from the camera, 2 = direct light only "
                        f"(default {d['max_depth']['path']})")
    p.add_argument("--background", type=t["background"], metavar="R,G,B[:R,G,B]|IMAGE",
                   help="background colour, top:bottom of a vertical gradient (linear RGB), or a "
                        "latitude-longitude environment image (.exr, .png, .jpg)")
    p.add_argument("--sampler", type=t["sampler"], metavar="NAME",
                   help="sobol (default: Owen-scrambled Sobol) or stratified (jittered strata)")
    p.add_argument("--filter", type=t["filter"], metavar="NAME[:RADIUS]",
                   help="reconstruction filter: box (default, radius 0.5), tent (1), gaussian (1.5), "
                        "mitchell (2); radius in pixels")
    p.add_argument("--tonemap", type=t["tonemap"], metavar="NAME",
                   help="PNG tone curve: clamp (default, classic), srgb or filmic")
    p.add_argument("--exposure", type=t["exposure"], metavar="STOPS",
                   help=f"scale the PNG by 2^STOPS first (default {d['exposure']['whitted']:g})")
    p.add_argument("--lens", type=t["lens"], metavar="TYPE",
                   help="camera: pinhole (default), thin, ortho, fisheye or panorama")
    p.add_argument("--aperture", type=t["aperture"], metavar="D",
                   help=f"thin lens: lens diameter in scene units (default {d['aperture']['whitted']:g}, a pinhole)")
    p.add_argument("--focal-distance", type=t["focal_distance"], metavar="D",
                   help="thin lens: distance of the sharp plane; ortho: where the view is as wide as "
                        "the pinhole's (default: the length of the view vector)")
    p.add_argument("--fov", type=t["fov"], metavar="DEGREES",
                   help=f"fisheye: field of view across the image circle (default {d['fov']['whitted']:g})")
    p.add_argument("--shutter", type=t["shutter"], metavar="OPEN,CLOSE",
                   help="shutter interval (default {:g},{:g})".format(*d["shutter"]["whitted"]))
    p.add_argument("--integrator", type=t["integrator"], metavar="NAME",
                   help="whitted (default: recursive ray tracing, the classic look), path (physically based "
                        "path tracing), photon (direct light, mirrors and glass, caustics from a photon map) or "
                        "bdpt (bidirectional path tracing) or mlt (Metropolis light transport over BDPT; --spp: "
                        "mutations per pixel)")
    p.add_argument("--photons", type=t["photons"], metavar="N",
                   help=f"photon mapping: photons emitted for the caustic map (default {d['photons']['photon']})")
    p.add_argument("--photon-k", type=t["photon_k"], metavar="K",
                   help=f"photon mapping: nearest photons in each caustic estimate (default {d['photon_k']['photon']})")
    p.add_argument("--radiosity-file", metavar="FILE",
                   help="radiosity: read the solution from FILE if it was solved for this scene and settings, "
                        "else solve it and write it there (another view of the scene then skips the solve)")
    p.add_argument("--min-spp", type=t["min_spp"], metavar="N",
                   help=f"adaptive sampling: samples every pixel takes first (default {d['min_spp']['whitted']})")
    p.add_argument("--noise-threshold", type=t["noise_threshold"], metavar="X",
                   help="adaptive sampling: a pixel stops when the standard error of its brightness is "
                        f"below X times that brightness (default {d['noise_threshold']['whitted']:g}: off)")
    p.add_argument("--denoise", action=argparse.BooleanOptionalAction, default=None,
                   help="denoise the image with Intel Open Image Denoise, guided by the albedo and normal of "
                        "the primary hits (--no-denoise: not even when the script asks); an EXR keeps the "
                        "noisy image as its 'noisy' layer")
    p.add_argument("--preview", metavar="PATH", help="rewrite this image with the passes done so far")
    p.add_argument("--preview-every", type=options.at_least(0, True), default=10.0, metavar="SECONDS",
                   help="seconds between preview rewrites (default 10)")
    p.add_argument("--watch", action="store_true",
                   help="render again whenever the scene or a file it read changes (until Ctrl-C), writing "
                        "the image as passes finish; an error keeps the last good image")
    p.add_argument("--bounds", action="store_true", help="draw each mesh as its bounding box")
    p.add_argument("--asset-path", action="append", metavar="DIR", default=[],
                   help="also look for meshes here (repeatable; $RT_ASSET_PATH too)")
    p.add_argument("--allow-read", action="append", metavar="DIR", default=[],
                   help="let the scene read files in DIR too (repeatable); by default it reads only in its own "
                        "folder, the current directory and the asset path")
    p.add_argument("--allow-write", action="append", metavar="DIR", default=[],
                   help="let the scene's gr.render names write in DIR too (repeatable); by default only in the "
                        "current directory and the scene's folder (-o writes anywhere)")
    p.add_argument("--frames", metavar="A-B", help="render frames A..B of an animation (the script reads frame, "
                   "time, frames); -o OUT_%%04d.png numbers the files")
    p.add_argument("--fps", type=options.number, default=24.0, metavar="F",
                   help="frames per second: the script's time is (frame - 1) / F seconds (default 24)")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress bar and no closing line")
    p.add_argument("--version", action="version", version=f"rt {__version__}")
    return p


def _show_progress(args) -> bool:
    """A bar only where someone watches: not with -q, and only when stderr is a terminal
    (redrawn in a log file, it was a hundred lines of bars)."""
    return not args.quiet and sys.stderr.isatty()


class _Progress:
    """A tqdm bar on stderr counting finished rows; it appears only for renders that take
    longer than a second, and is erased when done. Called with the rows done so far."""

    def __init__(self, rows: int, label: str, enabled: bool):
        self.bar = None
        self.done = 0
        if enabled:
            from tqdm import tqdm  # deferred: 0.09 s, and only for a bar (see the imports above)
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


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv and argv[0] in SUBCOMMANDS:
        module, fn, _, _ = SUBCOMMANDS[argv[0]]
        run = functools.partial(getattr(importlib.import_module(module), fn), argv[1:])
    else:
        run = functools.partial(_run, parser().parse_args(argv))
    try:
        with warnings.catch_warnings():
            warnings.showwarning = _warning_line(warnings.showwarning)
            return run()
    except RtError as e:
        # `path:line: message`, or `rt: message` for an error tied to no file (a flag, an
        # output folder), so that a line in a log says who wrote it.
        line = printable(str(e))
        print(line if e.path is not None else f"rt: {line}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print("rt: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except MemoryError as e:
        # What the estimates before each big allocation (raytracer/memory.py) did not see
        # coming; the core's std::bad_alloc arrives as a MemoryError too.
        from raytracer.memory import out_of_memory_message
        print(f"rt: {out_of_memory_message(e)}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except BrokenPipeError:
        # The reader went away (`rt explain ... | head`): what was asked for is no longer
        # wanted. Python's own flush at exit would fail on the same pipe, so stdout is
        # pointed at nothing first; 141 is what a shell reports for SIGPIPE.
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 141


def explain_main(argv: list[str]) -> int:
    """rt explain SCENE X Y [--json] [--call N] [render flags]: the ray tree of one pixel
    (docs/cli.md, "rt explain"). The render flags are rt's own (the same parser)."""
    import json  # deferred: only for this subcommand

    from raytracer.api import RenderSettings, explain  # deferred: the render stack (see the imports above)
    from raytracer.explain import text

    p = parser()
    p.prog = "rt explain"
    p.usage = "rt explain SCENE X Y [--json] [--call N] [-h] [render flags: --spp N, --integrator NAME, --seed N, ...]"
    p.description = textwrap.fill("The ray tree of pixel X, Y, as the integrator traces it: each ray's origin and direction, what "
                     "it hits (the node and the line of the gr call that made it, the material and its line), the "
                     "normal, each light's shadow ray and what blocks it, and the colour each term adds. X, Y are "
                     "pixel coordinates of the rendered image: 0,0 is the top-left corner, X grows to the right, Y "
                     "down. With --spp N, N samples (paths) are shown.", 88)
    scene_arg = next(a for a in p._actions if a.dest == "scene")
    scene_arg.metavar, scene_arg.help = "SCENE X Y", "the scene script, then the pixel's column X and row Y"
    p.add_argument("--json", action="store_true", help="print the tree as JSON instead")
    p.add_argument("--call", type=int, default=1, metavar="N",
                   help="explain the N-th gr.render call of the script (default 1)")
    args = p.parse_args(argv)
    if len(args.scene) != 3:
        raise RtError(f"explain: a scene and the pixel's X and Y expected, got {' '.join(args.scene)!r}")
    for flag, given in (("-o", args.output), ("--preview", args.preview), ("--watch", args.watch)):
        if given:
            raise RtError(f"explain: {flag} does not apply (rt explain writes no image)")
    scene, *xy = args.scene
    try:
        x, y = (int(v) for v in xy)
    except ValueError:
        raise RtError(f"explain: the pixel's X and Y must be whole numbers, got {xy[0]!r} {xy[1]!r}") from None
    if not Path(scene).is_file():
        raise RtError("no such scene file", scene)
    fields = {f.name for f in dataclasses.fields(RenderSettings)}
    overrides = {k: v for k, v in vars(args).items() if k in fields and v is not None}
    if args.size:
        overrides["size"] = args.size
    overrides["lens"] = {k: v for k, v in (("type", args.lens), ("aperture", args.aperture),
                                           ("focal_distance", args.focal_distance), ("fov", args.fov)) if v is not None}
    frame, frames = 1, 1
    if args.frames:
        from raytracer.animation import parse_frames  # deferred: the render stack (see the imports above)
        chosen = parse_frames(args.frames)
        if len(chosen) != 1:
            raise RtError(f"explain: --frames: one frame expected (like 12-12), got '{args.frames}'")
        frame = frames = chosen[0]
    from raytracer.access import Access  # deferred: the render stack (see the imports above)
    from raytracer.api import load
    loaded = load(scene, bounds=args.bounds, asset_path=args.asset_path, frame=frame, frames=frames, fps=args.fps,
                  access=Access.make(args.allow_read, args.allow_write), keep_sources=True,   # names and lines
                  shutter=overrides.get("shutter"))
    if not 1 <= args.call <= len(loaded):
        raise RtError(f"explain: --call {args.call}: the script makes {len(loaded)} gr.render call(s)")
    tree = explain(loaded, x, y, index=args.call - 1, **overrides)
    print(json.dumps(tree, indent=1) if args.json else text(tree))
    return 0


def _warning_line(fallback):
    """A scene's warning (errors.SceneWarning) as one line, `path:line: warning: message`,
    each distinct line once per command: the frames of an animation run the script again."""
    shown = set()

    def show(message, category, filename, lineno, file=None, line=None):
        if not issubclass(category, SceneWarning):
            return fallback(message, category, filename, lineno, file, line)
        text = printable(f"{filename}:{lineno}: warning: {message}")
        if text not in shown:
            shown.add(text)
            print(text, file=sys.stderr)
    return show


def scene_files(patterns: list[str]) -> list[str]:
    """The scene arguments with globs expanded (sorted); a name that exists is taken as it is."""
    out = []
    for pat in patterns:
        if Path(pat).exists() or not glob.has_magic(pat):
            out.append(pat)
            continue
        hits = sorted(glob.glob(pat, recursive=True))
        if not hits:
            raise RtError("no scene file matches", pat)
        out += hits
    return out


def _run(args) -> int:
    from raytracer.access import Access  # deferred: the render stack (see the imports above)
    from raytracer.animation import parse_frames
    from raytracer.api import RenderSettings

    args.access = Access.make(args.allow_read, args.allow_write)   # what the scenes may read and write
    if args.output and not args.output.lower().endswith((".png", ".exr")):
        raise RtError(f"-o: a file name ending in .png or .exr expected, got '{args.output}'")
    scenes = scene_files(args.scene)
    for scene in scenes:
        if not Path(scene).is_file():
            raise RtError("no such scene file", scene)
    if len(scenes) > 1 and args.output and "{scene}" not in args.output:
        raise RtError(f"-o: with {len(scenes)} scenes the name must contain {{scene}} (the scene's "
                      f"file name without .lua), like 'out/{{scene}}.png', got '{args.output}'")
    frames = parse_frames(args.frames) if args.frames else None
    if args.fps <= 0:
        raise RtError(f"--fps: a number above 0 expected, got {args.fps:g}")
    if args.preview:
        from raytracer.imageio.write import check_writable  # deferred: the render stack
        if not args.preview.lower().endswith((".png", ".exr")):
            raise RtError(f"--preview: a file name ending in .png or .exr expected, got '{args.preview}'")
        check_writable(args.preview, make_folders=True)
    w, h = args.size or (None, None)
    lens = {k: v for k, v in (("type", args.lens), ("aperture", args.aperture),
                              ("focal_distance", args.focal_distance), ("fov", args.fov)) if v is not None}
    settings = RenderSettings(width=w, height=h, spp=args.spp, seed=args.seed, max_depth=args.max_depth,
                              background=args.background, threads=args.threads, sampler=args.sampler,
                              filter=args.filter, lens=lens, shutter=args.shutter, integrator=args.integrator,
                              min_spp=args.min_spp, noise_threshold=args.noise_threshold,
                              preview_every=args.preview_every, tonemap=args.tonemap, exposure=args.exposure,
                              photons=args.photons, photon_k=args.photon_k, denoise=args.denoise,
                              radiosity_file=args.radiosity_file)
    if args.watch:
        if len(scenes) != 1 or frames:
            raise RtError("--watch: one scene and no --frames expected" +
                          (f", got {len(scenes)} scenes" if len(scenes) != 1 else ", got --frames"))
        from raytracer import watch  # deferred: watchfiles, only for --watch
        scene, output = scenes[0], args.output
        every = dataclasses.replace(settings, preview_every=0.0)   # each finished pass is written
        return watch.run(scene, lambda files: _render_scene(args, scene, output, None, every, files), args.quiet)
    for scene in scenes:
        output = args.output.replace("{scene}", Path(scene).stem) if args.output else None
        status = _render_scene(args, scene, output, frames, settings)
        if status:
            return status
    return 0


def _render_scene(args, scene: str, output: str | None, frames: list[int] | None, settings,
                  files: list | None = None) -> int:
    """Every frame (one, without --frames) of one scene; the meshes are parsed once, and
    each frame's files are written while the next one renders. `files`, if given, gets
    the files the scene read (--watch watches them)."""
    # deferred: the render stack (see the imports above)
    from raytracer.animation import FrameWriter
    from raytracer.batch.hashing import RecordingAssetCache
    from raytracer.scene.assets import asset_search_path

    assets = RecordingAssetCache(asset_search_path(args.asset_path))
    with FrameWriter(background=bool(frames) and len(frames) > 1) as writer:
        for frame in frames or [1]:
            status = _render_frame(args, scene, output, frames, frame, assets, settings, writer, files)
            if status:
                return status
    return 0


def _render_frame(args, scene, output, frames, frame, assets, settings, writer, files=None) -> int:
    # deferred: the render stack (see the imports above)
    from raytracer.animation import frame_output
    from raytracer.api import load, provenance_for
    from raytracer.driver import render_job, tone_for
    from raytracer.imageio.write import check_writable, write_image

    loaded = load(scene, bounds=args.bounds, assets=assets, frame=frame,
                  frames=len(frames) if frames else 1, fps=args.fps, access=args.access, shutter=settings.shutter)
    if files is not None:
        files.extend(loaded.files)
    for job in loaded:   # each is rendered once here: its shapes can go once the core has them
        job.flat.single_use = True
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
        names = options.output_names(pattern, script_names)
    else:
        names = options.output_names(output, script_names)
    # Folders in a name the user gave (-o) are made when its image is written, as `rt batch`
    # does; a script's own names must be in folders that exist (a scene from elsewhere does
    # not get to make folders where it is run).
    make_folders = output is not None
    for job, name in zip(loaded, names):
        if output is None:   # a name the scene gave: only where it may write (raytracer/access.py)
            args.access.check_write(name, scene, job.where)
        try:
            check_writable(name, make_folders=make_folders)
        except RtError as e:
            if output:
                raise
            raise RtError(f"gr.render: {e.message}", job.where.path, job.where.line) from None
    for index, (job, name) in enumerate(zip(loaded, names)):
        t0 = time.perf_counter()
        # EXR files get the AOV layers; PNGs the tone curve.
        job_settings = dataclasses.replace(settings, aovs=name.lower().endswith(".exr"))
        tone = tone_for(job, job_settings)

        # --watch writes the image itself as passes finish; --preview a file of its own.
        preview_path = name if args.watch else args.preview

        def preview(result, tone=tone, path=preview_path):
            write_image(path, result.image, layers=result.layers, make_folders=True, **tone)

        with _Progress(settings.height or job.height, Path(name).name, enabled=_show_progress(args)) as progress:
            result = render_job(job, job_settings, progress, preview=preview if preview_path else None)
        meta = provenance_for(loaded, index, job_settings, result, time.perf_counter() - t0)
        if not result.complete:
            writer.wait()
            if result.passes_done == 0:
                print(f"rt: interrupted before the first pass of {name} was finished; nothing written",
                      file=sys.stderr)
                return EXIT_INTERRUPTED
            write_image(name, result.image, layers=result.layers, metadata=meta, make_folders=make_folders, **tone)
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
                denoised = f", denoised in {result.denoise_seconds:.2f} s" if result.denoised else ""
                print(f"{name}: {result.width}x{result.height}, {spp}, {mrays:.2f} M rays, "
                      f"{secs:.2f} s, {mrays / max(secs, 1e-9):.1f} Mrays/s{denoised}")
        writer.write(name, result.image, meta, closing_line, layers=result.layers, make_folders=make_folders,
                     **tone)
    return 0


if __name__ == "__main__":
    sys.exit(main())
