"""Provenance: what made an image, stored in the image itself. PNG files carry it as text
chunks (tEXt, or iTXt for text outside Latin-1), EXR files as string attributes of the
header. Every key starts with `rt.`; `rt info IMAGE` prints them.

Keys written (all values are strings in the file; `rt info --json` gives them their types,
KEY_TYPES):
  rt.version      rt's version                       rt.scene        the scene file as given
  rt.scene_hash   sha256 of the script and every file it read (Lua modules, meshes)
  rt.seed, rt.spp, rt.size (WxH), rt.render_time (seconds, wall clock of the render)
  rt.spp          the samples per pixel the image has: for a partial image, those finished
  rt.partial      "true" on the image of an interrupted render (Ctrl-C), absent otherwise
  rt.spp_requested  a partial image's samples per pixel asked for
  rt.settings     JSON: the settings that decide the pixels (overrides and script options)
  rt.frame, rt.time, rt.frames   the animation globals the script saw
  rt.tiles        how many row bands it was rendered in, when more than one
  rt.denoised     "true" when the image is the denoiser's output (denoise=true), absent otherwise
  rt.denoiser     what denoised it ("Intel Open Image Denoise 2.5.1")
  rt.denoise_time seconds spent denoising (previews included)
"""
from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

from raytracer import __version__
from raytracer.errors import RtError
from raytracer.imageio.guard import open_image

PREFIX = "rt."
# The order `rt info` prints the keys in; unknown rt.* keys follow, sorted.
KEY_ORDER = ["version", "scene", "scene_hash", "size", "spp", "partial", "spp_requested", "seed", "render_time",
             "frame", "time", "frames", "tiles", "denoised", "denoiser", "denoise_time", "settings"]
# The type of each key's value, for `rt info --json` (the files hold text). Keys not named
# here (rt.job, rt.job_key, keys of other versions) stay text: a hex digest of digits only is
# still a string.
KEY_TYPES = {"spp": int, "spp_requested": int, "seed": int, "render_time": float, "frame": int, "time": float,
             "frames": int, "tiles": int, "partial": bool, "settings": dict, "denoised": bool,
             "denoise_time": float}


def provenance(*, scene: str, scene_hash: str, width: int, height: int, spp: int, seed: int,
               seconds: float, settings: dict, animation: dict | None = None, partial: bool = False,
               spp_requested: int | None = None, **extra) -> dict[str, str]:
    """The metadata dict for write_image(..., metadata=...). A partial image (an interrupted
    render's passes so far) gives `spp` the samples it has and `spp_requested` those asked for."""
    meta = {
        "rt.version": __version__,
        "rt.scene": str(scene),
        "rt.scene_hash": scene_hash,
        "rt.size": f"{width}x{height}",
        "rt.spp": str(spp),
        "rt.seed": str(seed),
        "rt.render_time": f"{seconds:.3f}",
        "rt.settings": json.dumps(settings, sort_keys=True, default=str),  # a FilterSpec as "box:0.5"
    }
    if partial:
        meta["rt.partial"] = "true"
        meta["rt.spp_requested"] = str(spp_requested if spp_requested is not None else spp)
    for k, v in (animation or {}).items():
        meta[f"rt.{k}"] = str(v)
    for k, v in extra.items():
        meta[f"rt.{k}"] = str(v)
    return meta


def png_info(metadata: dict[str, str] | None):
    """A PngInfo holding the metadata (None when there is none)."""
    if not metadata:
        return None
    from PIL.PngImagePlugin import PngInfo  # deferred: 0.04 s, only when an image file is read or written
    info = PngInfo()
    info.add_text("Software", f"rt {__version__}")
    for k, v in metadata.items():
        info.add_text(k, v)   # Pillow writes iTXt when the value is not Latin-1
    return info


def read_metadata(path: str | Path) -> dict[str, str]:
    """Every rt.* entry of a PNG's text chunks or an EXR's header."""
    p = Path(path)
    if not p.is_file():
        raise RtError("no such image file", str(p))
    if p.suffix.lower() == ".exr":
        import OpenEXR  # deferred: only EXR files need it, and it takes 0.2 s to import
        try:
            header = OpenEXR.File(str(p), header_only=True).header()
        except (RuntimeError, OSError) as e:   # OpenEXR's own wording follows
            raise RtError(f"not a readable EXR file ({e})", str(p)) from None
        return {k: str(v) for k, v in header.items() if k.startswith(PREFIX)}
    from PIL import UnidentifiedImageError  # deferred: 0.04 s, only when an image file is read or written
    try:
        with open_image(p) as im:
            im.load()
            text = dict(getattr(im, "text", {}) or {})
    except (UnidentifiedImageError, OSError) as e:
        raise RtError(f"not a readable PNG or EXR image ({e})", str(p)) from None
    return {k: str(v) for k, v in text.items() if k.startswith(PREFIX)}


def typed(meta: dict[str, str]) -> dict:
    """The metadata with KEY_TYPES' values as numbers, booleans and the settings object, and
    the rt. prefix dropped. A value that does not parse as its type (a file edited by hand)
    stays the text it is."""
    out = {}
    for key, text in meta.items():
        name = key[len(PREFIX):] if key.startswith(PREFIX) else key
        kind = KEY_TYPES.get(name)
        try:
            if kind is bool:
                value = {"true": True, "false": False}[text.strip().lower()]
            elif kind is dict:
                value = json.loads(text)
            elif kind is not None:
                value = kind(text)
                if kind is float and not math.isfinite(value):   # JSON has no inf or nan
                    value = text
            else:
                value = text
        except (KeyError, ValueError):
            value = text
        out[name] = value
    return out


def format_metadata(meta: dict[str, str]) -> list[str]:
    keys = [PREFIX + k for k in KEY_ORDER if PREFIX + k in meta]
    keys += sorted(k for k in meta if k not in keys)
    width = max(len(k) - len(PREFIX) for k in keys)
    return [f"{k[len(PREFIX):]:<{width}}  {meta[k]}" for k in keys]


def info_main(argv: list[str]) -> int:
    """`rt info IMAGE...`: print each image's provenance. Exit 0; 1 when an image has none;
    2 when a file is missing or not an image."""
    p = argparse.ArgumentParser(prog="rt info", description="Print the provenance rt recorded in images.")
    p.add_argument("images", nargs="+", metavar="IMAGE", help="PNG or EXR files")
    p.add_argument("--json", action="store_true", help="print one JSON object per image instead")
    args = p.parse_args(argv)
    status = 0
    for i, image in enumerate(args.images):
        try:
            meta = read_metadata(image)
        except RtError as e:
            print(str(e), file=sys.stderr)
            return 2
        if args.json:
            print(json.dumps({"image": image, **typed(meta)}, sort_keys=True))
            continue
        if len(args.images) > 1:
            print(("\n" if i else "") + f"{image}:")
        if not meta:
            print(f"{image}: no rt provenance recorded (not written by rt, or by an rt before 0.1.0)",
                  file=sys.stderr)
            status = 1
            continue
        for line in format_metadata(meta):
            print(line)
    return status
