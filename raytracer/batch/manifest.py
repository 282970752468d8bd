"""`rt batch` manifests: a TOML file of jobs, each a scene with its own overrides.

    [defaults]                 # optional: every job starts from these
    size = "160x120"
    spp = 4

    [[job]]
    scene = "../demo.lua"      # paths are relative to the manifest's folder
    output = "out/demo.png"
    seed = 3

    [[job]]
    scene = "../animation/spin.lua"
    frames = "1-24"
    output = "out/spin_%04d.png"
    reference = "refs/spin_%04d.png"

Errors name the manifest's line: `jobs.toml:7: job 2: spp: a whole number >= 1 expected, got 0`.
"""
from __future__ import annotations

import argparse
import math
import os
import re
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

from raytracer import options
from raytracer.animation import DEFAULT_FPS, parse_frames
from raytracer.errors import RtError
from raytracer.imageio.write import check_writable
from raytracer.lua.values import describe, did_you_mean
from raytracer.settings import SETTINGS, Type

# field -> what it is (for the did-you-mean and docs/batch.md)
JOB_FIELDS = {
    "name": "a label for the report and messages (default: the scene's file name)",
    "scene": "the scene script (.lua), required",
    "output": "output file (.png/.exr); %04d is the frame number; default: the script's names",
    "size": "'WxH'",
    "spp": "samples per pixel",
    "seed": "jitter seed",
    "max_depth": "mirror bounces at most",
    "background": "'R,G,B' or 'R,G,B:R,G,B' (top:bottom)",
    "bounds": "draw meshes as their bounding boxes",
    "frames": "'A-B' or N: an animation's frames",
    "fps": "frames per second for the script's time",
    "reference": "reference image(s) for the report's diffs; %04d is the frame number",
    "asset_path": "list of extra mesh folders",
}
# The render options of docs/gr-api.md, each read as its `rt` flag reads its text
# (options.render_option_types).
RENDER_FIELDS = {
    "sampler": "'sobol' or 'stratified'",
    "filter": "'NAME' or 'NAME:RADIUS' (box, tent, gaussian, mitchell)",
    "tonemap": "the PNG's tone curve: 'clamp', 'srgb' or 'filmic'",
    "exposure": "the PNG's exposure in stops",
    "lens": "'pinhole', 'thin', 'ortho', 'fisheye' or 'panorama'",
    "aperture": "thin lens diameter (scene units)",
    "focal_distance": "thin lens focus / ortho view distance (scene units)",
    "fov": "fisheye field of view (degrees)",
    "shutter": "'OPEN,CLOSE' or [open, close]",
    "integrator": "'whitted', 'path', 'photon', 'bdpt' or 'mlt'",
    "photons": "photon mapping: photons emitted",
    "photon_k": "photon mapping: photons a caustic estimate takes",
    "min_spp": "adaptive sampling: samples before a pixel may stop",
    "noise_threshold": "adaptive sampling: relative standard error to stop at (0: off)",
    "denoise": "true or false: denoise with Intel Open Image Denoise",
}
JOB_FIELDS.update(RENDER_FIELDS)
_INT_FIELDS = {name: SETTINGS[name].minimum for name in ("spp", "seed", "max_depth")}   # -> the least allowed


@dataclass
class Job:
    name: str
    scene: Path
    where: str                       # 'jobs.toml:7' for messages
    output: str | None = None        # absolute pattern, or None: the script's names (manifest folder)
    size: tuple[int, int] | None = None
    spp: int | None = None
    seed: int | None = None
    max_depth: int | None = None
    background: tuple | None = None
    bounds: bool = False
    frames: range | None = None
    fps: float = DEFAULT_FPS
    reference: str | None = None
    asset_path: list[str] = field(default_factory=list)
    render: dict = field(default_factory=dict)   # RENDER_FIELDS as the rt flags parse them


@dataclass
class Manifest:
    path: Path
    jobs: list[Job]

    @property
    def folder(self) -> Path:
        return self.path.parent


def _job_lines(text: str) -> list[int]:
    """The line of each [[job]] header, in order."""
    return [i + 1 for i, line in enumerate(text.splitlines()) if re.match(r"\s*\[\[\s*job\s*\]\]", line)]


def _key_line(text: str, start: int, key: str) -> int:
    """The line of `key = ...` in the table whose header is line `start` (else `start`)."""
    lines = text.splitlines()
    i = max(start - 1, 0)
    if i < len(lines) and re.match(r"\s*\[", lines[i]):
        i += 1
    for j in range(i, len(lines)):
        if re.match(r"\s*\[", lines[j]):
            break
        if re.match(rf"\s*{re.escape(key)}\s*=", lines[j]):
            return j + 1
    return start


def load_manifest(path: str | Path) -> Manifest:
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except OSError as e:
        raise RtError(f"cannot read the manifest: {e.strerror}", str(p)) from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        m = re.search(r"\(at line (\d+), column (\d+)\)", str(e))
        msg = re.sub(r"\s*\(at line \d+, column \d+\)", "", str(e))
        raise RtError(f"not valid TOML: {msg}" + (f" (column {m.group(2)})" if m else ""), str(p),
                      int(m.group(1)) if m else None) from None
    unknown = [k for k in data if k not in ("defaults", "job")]
    if unknown:
        raise RtError(f"a top-level [defaults] table and [[job]] tables expected, got '{unknown[0]}'"
                      f"{did_you_mean(unknown[0], ['defaults', 'job'])}", str(p), _key_line(text, 1, unknown[0]))
    defaults = data.get("defaults", {})
    if not isinstance(defaults, dict):
        raise RtError("defaults: a table expected", str(p), _key_line(text, 1, "defaults"))
    default_line = next((i + 1 for i, ln in enumerate(text.splitlines()) if re.match(r"\s*\[\s*defaults\s*\]", ln)), 1)
    _check_fields(defaults, p, text, default_line, "defaults", allow_scene=False)
    jobs_raw = data.get("job", [])
    if not isinstance(jobs_raw, list) or not jobs_raw:
        raise RtError("no jobs: at least one [[job]] table with a scene expected", str(p), 1)
    starts = _job_lines(text)
    jobs = []
    for n, raw in enumerate(jobs_raw, 1):
        start = starts[n - 1] if n - 1 < len(starts) else 1
        if not isinstance(raw, dict):
            raise RtError(f"job {n}: a table expected ([[job]] with scene = ...), got {describe(raw)}", str(p),
                          start if n - 1 < len(starts) else _key_line(text, 1, "job"))
        _check_fields(raw, p, text, start, f"job {n}", allow_scene=True)
        merged = {**defaults, **raw}
        job = _job(merged, p, text, start, n)
        same = next((i for i, other in enumerate(jobs, 1) if job.output and other.output == job.output), None)
        if same:
            raise RtError(f"job {n}: output {raw.get('output', defaults.get('output'))!r} is job {same}'s too; "
                          f"each job needs its own output", str(p), _key_line(text, start, "output"))
        jobs.append(job)
    return Manifest(p, jobs)


def _check_fields(raw: dict, p: Path, text: str, start: int, what: str, allow_scene: bool) -> None:
    for k in raw:
        if k not in JOB_FIELDS or (k in ("scene", "name", "output") and not allow_scene):
            hint = did_you_mean(k, list(JOB_FIELDS))
            raise RtError(f"{what}: unknown field '{k}'{hint}; fields are {', '.join(JOB_FIELDS)}"
                          if k not in JOB_FIELDS else f"{what}: '{k}' belongs in a [[job]], not in [defaults]",
                          str(p), _key_line(text, start, k))


def _job(f: dict, p: Path, text: str, start: int, n: int) -> Job:
    def fail(key: str, expected: str) -> RtError:
        return RtError(f"job {n}: {key}: {expected} expected, got {f[key]!r}", str(p), _key_line(text, start, key))

    folder = p.parent
    if "scene" not in f:
        raise RtError(f"job {n}: a scene = \"file.lua\" field expected", str(p), start)
    if not isinstance(f["scene"], str):
        raise fail("scene", "a file name string")
    scene = folder / f["scene"]
    if not scene.is_file():
        raise RtError(f"job {n}: scene '{f['scene']}' not found (looked in {folder})", str(p),
                      _key_line(text, start, "scene"))
    job = Job(name=str(f.get("name", scene.stem)), scene=scene, where=f"{p}:{start}")
    for key, low in _INT_FIELDS.items():
        if key in f:
            if not isinstance(f[key], int) or isinstance(f[key], bool) or f[key] < low:
                raise fail(key, f"a whole number >= {low}")
            setattr(job, key, f[key])
    if "size" in f:
        try:
            job.size = options.size(f["size"]) if isinstance(f["size"], str) else None
        except argparse.ArgumentTypeError:
            job.size = None
        if job.size is None:
            raise fail("size", "'WIDTHxHEIGHT' like '512x384'")
    if "background" in f:
        try:
            job.background = options.background(f["background"]) if isinstance(f["background"], str) else None
        except argparse.ArgumentTypeError:
            job.background = None
        if job.background is None:
            raise fail("background", "'R,G,B' or 'R,G,B:R,G,B'")
    if "bounds" in f:
        if not isinstance(f["bounds"], bool):
            raise fail("bounds", "true or false")
        job.bounds = f["bounds"]
    if "frames" in f:
        spec = str(f["frames"]) if isinstance(f["frames"], (int, str)) and not isinstance(f["frames"], bool) else None
        if spec is None:
            raise fail("frames", "'A-B' or a frame number")
        try:
            job.frames = parse_frames(spec)
        except RtError as e:
            raise RtError(f"job {n}: {e.message.replace('--frames: ', 'frames: ')}", str(p),
                          _key_line(text, start, "frames")) from None
    if "fps" in f:
        if (not isinstance(f["fps"], (int, float)) or isinstance(f["fps"], bool) or not math.isfinite(f["fps"])
                or f["fps"] <= 0):
            raise fail("fps", "a number above 0")
        job.fps = float(f["fps"])
    for key in ("output", "reference"):
        if key in f:
            if not isinstance(f[key], str) or not f[key].lower().endswith((".png", ".exr")):
                raise fail(key, "a file name ending in .png or .exr")
            # Normalised, so that 'out/a.png' and 'out/../out/a.png' are seen to be one file.
            setattr(job, key, os.path.normpath(str(folder / f[key])))
            if key == "output":
                try:   # a folder in the way (a file named like it) is found now, not after rendering
                    check_writable(job.output.replace("%", "_"), make_folders=True)
                except RtError as e:
                    raise RtError(f"job {n}: output: {e.message}", str(p), _key_line(text, start, key)) from None
    if job.frames and len(job.frames) > 1 and job.output and "%" not in job.output:
        raise RtError(f"job {n}: output: with several frames the name needs the frame number as %04d, "
                      f"like 'out/spin_%04d.png', got {f['output']!r}", str(p), _key_line(text, start, "output"))
    flag_types = options.render_option_types()
    for key in RENDER_FIELDS:
        if key not in f:
            continue
        value = f[key]
        if key == "shutter" and isinstance(value, list):
            value = ",".join(str(v) for v in value)
        if isinstance(value, bool) and key in SETTINGS and SETTINGS[key].type == Type.boolean:
            value = "true" if value else "false"   # TOML's own true and false
        elif isinstance(value, bool) or not isinstance(value, (str, int, float)):
            raise fail(key, RENDER_FIELDS[key])
        try:
            job.render[key] = flag_types[key](str(value))
        except argparse.ArgumentTypeError as e:
            raise RtError(f"job {n}: {key}: {e}", str(p), _key_line(text, start, key)) from None
    if "asset_path" in f:
        ap = f["asset_path"]
        if not isinstance(ap, list) or not all(isinstance(x, str) for x in ap):
            raise fail("asset_path", "a list of folder names")
        job.asset_path = [str(folder / x) for x in ap]
    return job

