"""How far an image is from its reference.

FLIP (NVIDIA's perceptual metric, flip-evaluator) is the headline number: the mean of its
per-pixel error map, 0 identical, 1 as different as can be. RMSE and PSNR are over all
channels of the values compared; the worst pixel is the one with the largest FLIP error.

PNGs are compared as LDR: the 8-bit values / 255, as a viewer shows them. When either
image is an EXR both are compared as HDR (linear values; FLIP's HDR mode sweeps exposures).
An in-memory image (H, W, 3) float32 linear RGB, as render() returns, is compared as the
PNG rt would write from it (clamped and rounded to 8 bits), or as HDR against an EXR.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import flip_evaluator as flip
import numpy as np

from raytracer.errors import RtError
from raytracer.imageio.guard import open_image
from raytracer.imageio.write import to_8bit


@dataclass
class ImageDiff:
    flip: float                     # mean FLIP error
    rmse: float
    psnr: float                     # dB; inf when identical
    worst_xy: tuple[int, int]       # (x, y) of the largest FLIP error, (0, 0) is top-left
    worst_flip: float
    worst_ref: tuple[float, float, float]
    worst_out: tuple[float, float, float]
    mode: str                       # 'LDR' or 'HDR'
    width: int
    height: int

    def lines(self) -> list[str]:
        r = ", ".join(f"{v:.3f}" for v in self.worst_ref)
        o = ", ".join(f"{v:.3f}" for v in self.worst_out)
        psnr = "inf (identical)" if math.isinf(self.psnr) else f"{self.psnr:.2f} dB"
        worst = (f"worst  pixel x={self.worst_xy[0]} y={self.worst_xy[1]}: FLIP {self.worst_flip:.4f}, "
                 f"reference ({r}), image ({o})")
        return [f"flip   {self.flip:.5f}  (mean, {self.mode}, {self.width}x{self.height})",
                f"rmse   {self.rmse:.5f}", f"psnr   {psnr}", worst]


def _read_exr(path: Path) -> np.ndarray:
    import OpenEXR  # deferred: only EXR files need it, and it takes 0.2 s to import
    try:
        channels = OpenEXR.File(str(path)).channels()
    except (RuntimeError, OSError) as e:
        raise RtError(f"not a readable EXR file ({e})", str(path)) from None
    if "RGB" in channels:
        rgb = channels["RGB"].pixels
    elif all(c in channels for c in "RGB"):
        rgb = np.stack([channels[c].pixels for c in "RGB"], axis=-1)
    else:
        raise RtError(f"an EXR with R, G and B channels expected, it has {', '.join(sorted(channels))}", str(path))
    return np.asarray(rgb, dtype=np.float32)


def load_image(path: str | Path) -> tuple[np.ndarray, str]:
    """(H, W, 3) float32 and 'LDR' (PNG and other 8-bit images, in [0, 1]) or 'HDR' (EXR)."""
    p = Path(path)
    if not p.is_file():
        raise RtError("no such image file", str(p))
    if p.suffix.lower() == ".exr":
        return _read_exr(p), "HDR"
    from PIL import UnidentifiedImageError  # deferred: 0.04 s, only when an image file is read or written
    try:
        with open_image(p) as im:
            return np.asarray(im.convert("RGB"), dtype=np.float32) / 255.0, "LDR"
    except (UnidentifiedImageError, OSError) as e:
        raise RtError(f"not a readable image ({e})", str(p)) from None


def _as_image(img, hdr: bool) -> tuple[np.ndarray, str, str]:
    """(pixels, mode, label) of a path or an in-memory (H, W, 3) linear image."""
    if isinstance(img, (str, Path)):
        pixels, mode = load_image(img)
        return pixels, mode, str(img)
    a = np.asarray(img, dtype=np.float32)
    if a.ndim != 3 or a.shape[2] != 3:
        raise RtError(f"an (H, W, 3) image expected, got an array of shape {a.shape}")
    if hdr:
        return a, "HDR", "the image"
    return to_8bit(a).astype(np.float32) / 255.0, "LDR", "the image"


def compare(reference, image, *, heatmap: str | Path | None = None) -> ImageDiff:
    """Compare `image` with `reference` (paths, or (H, W, 3) arrays for `image`); write
    the FLIP error map as a magma heat map PNG to `heatmap` when given."""

    hdr = any(isinstance(x, (str, Path)) and str(x).lower().endswith(".exr") for x in (reference, image))
    ref, ref_mode, ref_label = _as_image(reference, hdr)
    out, out_mode, out_label = _as_image(image, hdr)
    if ref.shape != out.shape:
        raise RtError(f"{out_label} is {out.shape[1]}x{out.shape[0]} but {ref_label} is "
                      f"{ref.shape[1]}x{ref.shape[0]}: images of the same size expected")
    mode = "HDR" if "HDR" in (ref_mode, out_mode) else "LDR"
    if mode == "HDR" and (not np.isfinite(ref).all() or not np.isfinite(out).all()):
        raise RtError("the images hold inf or NaN values; FLIP needs finite ones")
    ref_f = np.ascontiguousarray(np.maximum(ref, 0.0) if mode == "HDR" else ref)
    out_f = np.ascontiguousarray(np.maximum(out, 0.0) if mode == "HDR" else out)
    error_map, mean, _ = flip.evaluate(ref_f, out_f, mode, applyMagma=False)
    error_map = error_map[..., 0]
    y, x = np.unravel_index(int(np.argmax(error_map)), error_map.shape)
    diff = (ref.astype(np.float64) - out.astype(np.float64))
    mse = float(np.mean(diff * diff))
    peak = 1.0 if mode == "LDR" else max(float(ref.max()), 1e-12)
    psnr = math.inf if mse == 0 else 10.0 * math.log10(peak * peak / mse)
    if heatmap is not None:
        write_heatmap(heatmap, ref_f, out_f, mode)
    return ImageDiff(float(mean), math.sqrt(mse), psnr, (int(x), int(y)), float(error_map[y, x]),
                     tuple(float(v) for v in ref[y, x]), tuple(float(v) for v in out[y, x]), mode,
                     ref.shape[1], ref.shape[0])


def write_heatmap(path: str | Path, ref: np.ndarray, out: np.ndarray, mode: str) -> None:
    """FLIP's error map through the magma colour map (black: no error, yellow: most)."""
    from PIL import Image  # deferred: 0.04 s, only when an image file is read or written

    coloured, _, _ = flip.evaluate(ref, out, mode, applyMagma=True, computeMeanError=False)
    rgb8 = (np.clip(coloured, 0.0, 1.0) * 255.0 + 0.5).astype(np.uint8)
    p = Path(path)
    try:
        Image.fromarray(rgb8, mode="RGB").save(p, format="PNG")
    except OSError as e:
        raise RtError(f"cannot write '{p}': {e.strerror or e}") from None
