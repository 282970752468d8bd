"""Image textures: reading PNG/JPEG (Pillow) and EXR (OpenEXR) into linear RGB, and the mip
pyramid the core filters with. Each distinct file is read once per process.

Colour images (PNG, JPEG) are stored sRGB-encoded, so they are decoded to linear RGB (the
tracer's colours are linear). EXR holds linear values already and is taken as is. Normal
maps and height maps hold data, not colour: gr.normal_map reads its file with no decoding."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from raytracer.imageio.guard import check_size, exr_size, open_image

# Peak bytes a texel takes while a texture is read and its mip pyramid built (float64 work
# arrays: measured 124 on a 2000x2000 PNG); checked before decoding (raytracer/memory.py).
TEXTURE_BYTES_PER_PIXEL = 128

IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg", ".exr")

_IMAGES: dict[tuple, list[np.ndarray]] = {}


class ImageError(Exception):
    """An image file that cannot be read, with a one-line reason."""


def srgb_to_linear(c: np.ndarray) -> np.ndarray:
    """The sRGB transfer function inverted (IEC 61966-2-1), c in [0, 1]."""
    c = np.asarray(c, dtype=np.float64)
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


def read_image(path: Path, decode_srgb: bool = True) -> np.ndarray:
    """(H, W, 3) float32 linear RGB; row 0 is the top of the image."""
    if path.suffix.lower() == ".exr":
        import OpenEXR  # deferred: only EXR files need it, and it takes 0.2 s to import
        try:
            check_size(*exr_size(path), TEXTURE_BYTES_PER_PIXEL, "a texture image")
            with OpenEXR.File(str(path)) as f:
                ch = f.channels()
                if "RGB" in ch:
                    rgb = np.asarray(ch["RGB"].pixels, dtype=np.float32)
                elif all(k in ch for k in "RGB"):
                    rgb = np.stack([np.asarray(ch[k].pixels, dtype=np.float32) for k in "RGB"], -1)
                elif "Y" in ch:
                    rgb = np.repeat(np.asarray(ch["Y"].pixels, dtype=np.float32)[..., None], 3, -1)
                else:
                    raise ImageError(f"no R, G, B or Y channels (has {', '.join(sorted(ch))})")
        except ImageError:
            raise
        except Exception as e:  # OpenEXR raises plain exceptions for broken files
            raise ImageError(str(e).splitlines()[0] if str(e) else type(e).__name__) from None
        if rgb.ndim != 3 or rgb.shape[2] < 3:
            raise ImageError("an RGB image expected")
        return np.ascontiguousarray(rgb[..., :3], dtype=np.float32)
    from PIL import UnidentifiedImageError  # deferred: 0.04 s, only when an image file is read or written
    try:
        with open_image(path) as im:
            check_size(*im.size, TEXTURE_BYTES_PER_PIXEL, "a texture image")
            if im.mode.startswith("I"):
                # 16-bit greyscale (height maps often are): Pillow gives 'I;16' or 'I', and
                # converting to RGB would clip at 255.
                grey = np.asarray(im, dtype=np.float64) / 65535.0
                data = np.repeat(grey[..., None], 3, axis=2)
            elif im.mode == "F":
                data = np.repeat(np.asarray(im, dtype=np.float64)[..., None], 3, axis=2)
            else:
                data = np.asarray(im.convert("RGB"), dtype=np.float64) / 255.0
    except (UnidentifiedImageError, OSError) as e:
        raise ImageError(str(e).splitlines()[0]) from None
    if decode_srgb:
        data = srgb_to_linear(data)
    return data.astype(np.float32)


def _box_axis(a: np.ndarray, n_out: int, axis: int) -> np.ndarray:
    """Box-filter axis `axis` of `a` down to n_out samples: each output averages the input
    interval it covers exactly (fractional texels weighted by their overlap), through the
    running sum, so odd sizes need no special case."""
    n = a.shape[axis]
    a = np.moveaxis(a, axis, 0).astype(np.float64)
    s = np.concatenate([np.zeros((1, *a.shape[1:])), np.cumsum(a, axis=0)])
    edges = np.arange(n_out + 1) * (n / n_out)
    i = np.minimum(np.floor(edges).astype(int), n - 1)
    f = (edges - i)[:, None, None] if a.ndim == 3 else (edges - i)[:, None]
    se = s[i] + f * (s[i + 1] - s[i])
    out = (se[1:] - se[:-1]) / (n / n_out)
    return np.moveaxis(out, 0, axis)


def mip_pyramid(image: np.ndarray) -> list[np.ndarray]:
    """Level 0 is the image; each next level halves both sizes (rounding down, at least 1)
    with a box filter, down to 1x1."""
    levels = [np.ascontiguousarray(image, dtype=np.float32)]
    while levels[-1].shape[0] > 1 or levels[-1].shape[1] > 1:
        cur = levels[-1].astype(np.float64)
        h, w = cur.shape[:2]
        cur = _box_axis(cur, max(1, h // 2), 0)
        cur = _box_axis(cur, max(1, w // 2), 1)
        levels.append(np.ascontiguousarray(cur, dtype=np.float32))
    return levels


def load_levels(path: Path, decode_srgb: bool = True) -> list[np.ndarray]:
    """The mip pyramid of an image file, read and built once per process (keyed by the
    resolved path, size and modification time: an edited file is read again)."""
    st = path.stat()
    key = (str(path.resolve()), st.st_size, st.st_mtime_ns, decode_srgb)
    if key not in _IMAGES:
        _IMAGES[key] = mip_pyramid(read_image(path, decode_srgb))
    return _IMAGES[key]


def clear_image_cache() -> None:
    _IMAGES.clear()
