"""Image files are written whole or not at all: to a temporary file in the same folder,
then renamed over the target (atomic on POSIX), so a crash never leaves half a PNG."""
from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from raytracer import _core
from raytracer.errors import RtError
from raytracer.imageio.metadata import png_info

TONEMAPS = tuple(_core.ToneMap.__members__)   # the tone curves' names (ext/integrators/settings.h)


def to_8bit(rgb: np.ndarray) -> np.ndarray:
    """Classic tone curve: linear values clamped to [0, 1], no gamma, rounded to 8 bits."""
    return (np.clip(rgb, 0.0, 1.0) * 255.0 + 0.5).astype(np.uint8)


def linear_to_srgb(c: np.ndarray) -> np.ndarray:
    """The sRGB transfer curve (IEC 61966-2-1) of values in [0, 1]."""
    return np.where(c <= 0.0031308, 12.92 * c, 1.055 * np.power(np.maximum(c, 0.0031308), 1 / 2.4) - 0.055)


def filmic(x: np.ndarray) -> np.ndarray:
    """Narkowicz's fit of the ACES filmic curve ("ACES Filmic Tone Mapping Curve", 2016),
    with his 0.6 pre-scale that matches the ACES reference: a soft shoulder that rolls
    highlights off towards 1 instead of clipping them, and a slight toe."""
    x = np.maximum(x, 0.0) * 0.6
    return np.clip(x * (2.51 * x + 0.03) / (x * (2.43 * x + 0.59) + 0.14), 0.0, 1.0)


def tone_map(rgb: np.ndarray, tonemap: str = "clamp", exposure: float = 0.0) -> np.ndarray:
    """Linear radiance -> display values in [0, 1]: scale by 2^exposure, then
    clamp: clip to [0, 1], no gamma (classic); srgb: clip, then the sRGB curve;
    filmic: the ACES fit above, then the sRGB curve."""
    x = np.asarray(rgb, np.float32) * np.float32(2.0 ** exposure)
    if tonemap == "clamp":
        return np.clip(x, 0.0, 1.0)
    if tonemap == "srgb":
        return linear_to_srgb(np.clip(x, 0.0, 1.0))
    if tonemap == "filmic":
        return linear_to_srgb(filmic(x))
    raise ValueError(f"unknown tone curve '{tonemap}' ({', '.join(TONEMAPS)})")


def check_writable(path: str | Path, *, make_folders: bool = False) -> None:
    """Fail before rendering, not after, when the output cannot be written. With
    `make_folders` a missing folder is fine when it can be made (write_image(make_folders=True)
    makes it when the image is written, so a render that fails or is stopped leaves none)."""
    p = Path(path)
    parent = p.parent   # Path('x.png').parent is Path('.')
    if not parent.is_dir():
        if os.path.lexists(parent) or not make_folders:
            raise RtError(f"cannot write '{p}': {_why_no_folder(parent)}")
        existing = parent.parent
        while not os.path.lexists(existing) and existing != existing.parent:
            existing = existing.parent
        if not existing.is_dir():
            raise RtError(f"cannot write '{p}': cannot make the folder '{parent}': {_why_no_folder(existing)}")
        if not os.access(existing, os.W_OK | os.X_OK):
            raise RtError(f"cannot write '{p}': cannot make the folder '{parent}': the folder '{existing}' "
                          f"is not writable")
        return
    if not os.access(parent, os.W_OK):
        raise RtError(f"cannot write '{p}': the folder '{parent}' is not writable")
    if p.is_dir():
        raise RtError(f"cannot write '{p}': it is a folder")


def _why_no_folder(folder: Path) -> str:
    """Why `folder`, which is not a folder, cannot hold a file."""
    if folder.is_symlink() and not folder.exists():
        return f"'{folder}' is a broken symbolic link"
    if os.path.lexists(folder):
        return f"'{folder}' is a file, not a folder"
    return f"the folder '{folder}' does not exist"


def _write_png(tmp: Path, rgb: np.ndarray, layers: dict, tonemap: str, exposure: float,
               metadata: dict[str, str] | None) -> None:
    from PIL import Image  # deferred: 0.04 s, only when an image file is read or written
    if tonemap == "clamp" and exposure == 0:
        pixels = to_8bit(rgb)   # bit for bit the classic curve
    else:
        pixels = to_8bit(tone_map(rgb, tonemap, exposure))
    Image.fromarray(pixels, mode="RGB").save(tmp, format="PNG", pnginfo=png_info(metadata))


def _write_exr(tmp: Path, rgb: np.ndarray, layers: dict, tonemap: str, exposure: float,
               metadata: dict[str, str] | None) -> None:
    import OpenEXR  # deferred: only EXR files need it, and it takes 0.2 s to import
    header = {"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage}
    header.update(metadata or {})  # string attributes in the EXR header
    channels = {"RGB": np.ascontiguousarray(rgb, dtype=np.float32)}
    # Extra layers: (H, W, 3) ones become NAME.R/G/B, (H, W) ones a single channel NAME.
    for name, a in (layers or {}).items():
        channels[name] = np.ascontiguousarray(a, dtype=np.float32)
    try:
        with OpenEXR.File(header, channels) as f:
            f.write(str(tmp))
    except RuntimeError as e:   # OpenEXR's own errors (a full disk among them): say it as an OSError does
        raise OSError(str(e).splitlines()[0] if str(e) else "OpenEXR could not write the file") from None


def write_image(path: str | Path, rgb: np.ndarray, *, layers: dict | None = None, tonemap: str = "clamp",
                exposure: float = 0.0, metadata: dict[str, str] | None = None, make_folders: bool = False) -> None:
    """Write (H, W, 3) linear RGB to `path`: EXR when it ends in .exr (scene-linear, plus
    the `layers`, name -> (H, W) or (H, W, 3) float32), PNG otherwise (through
    tone_map(tonemap, exposure); layers are not written to a PNG). `metadata` (provenance,
    see imageio/metadata.py) goes into PNG text chunks or EXR header attributes.
    `make_folders`: make the missing folders of `path` first (for names the user gave: -o,
    --preview, render(output=); check_writable(make_folders=True) checked them)."""
    p = Path(path)
    writer = _write_exr if p.suffix.lower() == ".exr" else _write_png
    write_atomically(p, lambda tmp: writer(tmp, rgb, layers, tonemap, exposure, metadata), make_folders)


def write_atomically(path: Path, write, make_folders: bool = False) -> None:
    """`write(tmp)` into a temporary file beside `path`, then rename it over `path`: the
    file is written whole or not at all. An OSError becomes a one-line RtError."""
    if make_folders:
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
        except OSError as e:   # a file in the way, no permission, a full disk
            raise RtError(f"cannot write '{path}': cannot make the folder '{path.parent}': "
                          f"{e.strerror or e}") from None
    remove_stale_temporaries(path)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        write(tmp)
        os.replace(tmp, path)
    except OSError as e:
        raise RtError(f"cannot write '{path}': {e.strerror or e}") from None
    finally:
        if tmp.exists():
            tmp.unlink()


def remove_stale_temporaries(path: Path) -> None:
    """Remove the temporary files of rt's own naming (`.NAME.PID.tmp`) beside `path` whose
    process is gone: what a SIGKILL during a write left behind (nothing else can remove
    them: the process died before its `finally`). A live process's file is its write in
    progress and is left alone."""
    prefix, suffix = f".{path.name}.", ".tmp"
    try:
        names = os.listdir(path.parent)   # Path('x.png').parent is Path('.')
    except OSError:
        return
    for name in names:
        pid = name[len(prefix):-len(suffix)] if name.startswith(prefix) and name.endswith(suffix) else ""
        if not pid.isdigit() or int(pid) == os.getpid():
            continue
        try:
            os.kill(int(pid), 0)
            continue   # alive (ours or another user's: PermissionError below)
        except ProcessLookupError:
            pass
        except (PermissionError, OverflowError, ValueError):
            continue
        try:
            (path.parent / name).unlink()
        except OSError:
            pass
