"""Image files are untrusted input (a texture, an environment, a reference, `rt info`'s
argument): one that claims more pixels than Pillow's limit (178,956,970, about 13,000
squared) is refused before it is decoded, as a one-line error, never a traceback or
gigabytes of memory. A file just over the limit (Pillow warns up to twice it) is refused
too, so the limit is one number.

Usage: `with pillow_guard(): ...Image.open(...)...`; the refusal is an OSError, which every
reader's existing handler already turns into its own one-line message."""
from __future__ import annotations

import re
import warnings
from contextlib import contextmanager

MAX_PIXELS = 178_956_970   # Pillow's Image.MAX_IMAGE_PIXELS default


class ImageTooLarge(OSError):
    """An image file claims more pixels than rt reads."""


@contextmanager
def pillow_guard():
    from PIL import Image  # deferred: 0.04 s, only when an image file is read
    with warnings.catch_warnings():
        warnings.simplefilter("error", Image.DecompressionBombWarning)
        try:
            yield
        except (Image.DecompressionBombError, Image.DecompressionBombWarning) as e:
            # Pillow says "Image size (N pixels) exceeds limit ...": N, if it still does.
            m = re.search(r"\((\d+) pixels\)", str(e))
            size = f"{m.group(1)} pixels" if m else "more pixels"
            raise ImageTooLarge(f"the image claims {size}, more than the {MAX_PIXELS} rt reads "
                                f"(a decompression bomb?)") from None
