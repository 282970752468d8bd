"""Image files are written whole or not at all: to a temporary file in the same folder,
then renamed over the target (atomic on POSIX), so a crash never leaves half a PNG."""
from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from raytracer.errors import RtError


def to_8bit(rgb: np.ndarray) -> np.ndarray:
    """Classic tone curve: linear values clamped to [0, 1], no gamma, rounded to 8 bits."""
    return (np.clip(rgb, 0.0, 1.0) * 255.0 + 0.5).astype(np.uint8)


def check_writable(path: str | Path) -> None:
    """Fail before rendering, not after, when the output cannot be written."""
    p = Path(path)
    parent = p.parent if str(p.parent) else Path(".")
    if not parent.is_dir():
        raise RtError(f"cannot write '{p}': the folder '{parent}' does not exist")
    if not os.access(parent, os.W_OK):
        raise RtError(f"cannot write '{p}': the folder '{parent}' is not writable")
    if p.is_dir():
        raise RtError(f"cannot write '{p}': it is a folder")


def _write_png(tmp: Path, rgb: np.ndarray, metadata: dict[str, str] | None = None) -> None:
    from PIL import Image

    from raytracer.imageio.metadata import png_info
    Image.fromarray(to_8bit(rgb), mode="RGB").save(tmp, format="PNG", pnginfo=png_info(metadata))


def _write_exr(tmp: Path, rgb: np.ndarray, metadata: dict[str, str] | None = None) -> None:
    import OpenEXR
    header = {"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage}
    header.update(metadata or {})  # string attributes in the EXR header
    with OpenEXR.File(header, {"RGB": np.ascontiguousarray(rgb, dtype=np.float32)}) as f:
        f.write(str(tmp))


def write_image(path: str | Path, rgb: np.ndarray, metadata: dict[str, str] | None = None) -> None:
    """Write (H, W, 3) linear RGB to `path`: EXR when it ends in .exr, PNG otherwise.
    `metadata` (provenance, see imageio/metadata.py) goes into PNG text chunks or EXR
    header attributes."""
    p = Path(path)
    tmp = p.with_name(f".{p.name}.{os.getpid()}.tmp")
    writer = _write_exr if p.suffix.lower() == ".exr" else _write_png
    try:
        writer(tmp, rgb, metadata)
        os.replace(tmp, p)
    except OSError as e:
        raise RtError(f"cannot write '{p}': {e.strerror or e}") from None
    finally:
        if tmp.exists():
            tmp.unlink()
