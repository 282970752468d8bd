"""Reading environment images (latitude-longitude, row 0 the zenith) for the background:
EXR as stored (linear), PNG and JPEG decoded from sRGB to linear."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from raytracer.errors import SceneError
from raytracer.imageio.guard import check_size, exr_size, open_image

# Peak bytes a pixel of an environment image takes while it is read (float32 work arrays)
# and its importance-sampling tables are built; checked before decoding (raytracer/memory.py).
ENV_BYTES_PER_PIXEL = 64

ENV_SUFFIXES = (".exr", ".png", ".jpg", ".jpeg")


def srgb_to_linear(c: np.ndarray) -> np.ndarray:
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


def find_environment(name: str, where, reads=None) -> Path:
    """The file `name` names: as given (absolute, or from the current folder), else beside
    the scene script that named it. With `reads` (access.Reads: a scene's name) only files
    the scene may read are looked at."""
    p = Path(name)
    candidates = [p] if p.is_absolute() else [p, Path(where.path).parent / p] if where else [p]
    found = next((c for c in candidates if c.is_file()), None) if reads is None else \
        reads.first("gr.render: background", name, candidates, where)
    if found is not None:
        return found
    looked = ", ".join(f"'{c}'" for c in candidates)
    raise SceneError(f"gr.render: background: environment image '{name}' not found (looked for {looked})",
                     getattr(where, "path", None), getattr(where, "line", None))


def read_environment(name: str, where=None) -> np.ndarray:
    """(H, W, 3) float32 linear RGB of the environment image `name`."""
    path = find_environment(name, where)
    loc = (getattr(where, "path", None), getattr(where, "line", None))
    try:
        if path.suffix.lower() == ".exr":
            import OpenEXR  # deferred: only EXR files need it, and it takes 0.2 s to import
            check_size(*exr_size(path), ENV_BYTES_PER_PIXEL, "an environment image")
            with OpenEXR.File(str(path)) as f:
                ch = f.channels()
                if "RGB" in ch or "RGBA" in ch:
                    rgb = np.asarray(ch["RGB" if "RGB" in ch else "RGBA"].pixels, np.float32)[..., :3]
                elif all(c in ch for c in "RGB"):
                    rgb = np.stack([np.asarray(ch[c].pixels, np.float32) for c in "RGB"], axis=-1)
                else:
                    raise SceneError(f"gr.render: background: '{path}' has no R, G, B channels (it has "
                                     f"{', '.join(sorted(ch))})", *loc)
        else:
            with open_image(path) as im:
                check_size(*im.size, ENV_BYTES_PER_PIXEL, "an environment image")
                rgb = srgb_to_linear(np.asarray(im.convert("RGB"), np.float32) / 255.0).astype(np.float32)
    except SceneError:
        raise
    except Exception as e:  # a corrupt or unreadable file: say which and why, on one line
        raise SceneError(f"gr.render: background: cannot read environment image '{path}': {e}", *loc) from None
    return np.ascontiguousarray(rgb.reshape(rgb.shape[0], rgb.shape[1], 3), dtype=np.float32)
