"""Image files are untrusted input (a texture, an environment, a reference, `rt info`'s
argument): one that claims more pixels than Pillow's limit (178,956,970, about 13,000
squared: Pillow's error threshold, twice its MAX_IMAGE_PIXELS) is refused before it is
decoded, as a one-line error, never a traceback or gigabytes of memory. Pillow's warning
between MAX_IMAGE_PIXELS and that is silenced (it was turned into a refusal that named the
wrong limit, so a 12000x12000 texture was called a bomb): below the limit, what decides is
whether the image fits in the memory left (check_size).

Usage: `with open_image(path) as im: ...` (or `with pillow_guard(): ...Image.open(...)...`);
the refusal is an OSError, which every reader's existing handler already turns into its own
one-line message. So is every other failure of Pillow's decoders on a broken file: they
raise ValueError, SyntaxError, struct.error, EOFError, IndexError and more besides OSError
(tests/fuzz/image_fuzzer.py found them), and only PNG and JPEG are opened at all, whatever a
file's name says: rt reads no other format, and each other plugin is more untrusted code.

`check_size(width, height, bytes_per_pixel, what)` refuses, as the same kind of OSError, an
image whose decoding would take more memory than is left (raytracer/memory.py)."""
from __future__ import annotations

import re
import warnings
from contextlib import contextmanager

from raytracer.errors import RtError

MAX_PIXELS = 178_956_970   # Pillow's Image.MAX_IMAGE_PIXELS default
FORMATS = ("PNG", "JPEG")  # what Pillow may open for rt (EXR goes through OpenEXR)


class ImageTooLarge(OSError):
    """An image file claims more pixels than rt reads."""


class ImageBroken(OSError):
    """Pillow failed on a file's data with an exception other than OSError."""


def check_size(width: int, height: int, bytes_per_pixel: float, what: str = "an image") -> None:
    """Refuse an image (`what`: 'a texture image') that would need more memory than is left."""
    from raytracer.memory import refusal  # deferred: only when an image is read
    message = refusal(float(width) * float(height) * bytes_per_pixel, f"{what} of {width}x{height} pixels")
    if message:
        raise ImageTooLarge(message)


def exr_size(path) -> tuple[int, int]:
    """(width, height) of an EXR file from its header alone (OpenEXR's errors pass through)."""
    import OpenEXR  # deferred: only EXR files need it, and it takes 0.2 s to import
    (x0, y0), (x1, y1) = OpenEXR.File(str(path), header_only=True).header()["dataWindow"]
    return int(x1) - int(x0) + 1, int(y1) - int(y0) + 1


@contextmanager
def open_image(path):
    """Pillow's Image.open(path) for PNG and JPEG only, under pillow_guard."""
    from PIL import Image  # deferred: 0.04 s, only when an image file is read
    with pillow_guard(), Image.open(path, formats=FORMATS) as im:
        yield im


@contextmanager
def pillow_guard():
    from PIL import Image  # deferred: 0.04 s, only when an image file is read
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", Image.DecompressionBombWarning)
        try:
            yield
        except (Image.DecompressionBombError, Image.DecompressionBombWarning) as e:
            # Pillow says "Image size (N pixels) exceeds limit ...": N, if it still does.
            m = re.search(r"\((\d+) pixels\)", str(e))
            size = f"{m.group(1)} pixels" if m else "more pixels"
            raise ImageTooLarge(f"the image claims {size}, more than the {MAX_PIXELS} rt reads "
                                f"(a decompression bomb?)") from None
        except (OSError, RtError):
            raise
        except MemoryError as e:
            from raytracer.memory import out_of_memory_message  # deferred, as above
            raise ImageTooLarge(out_of_memory_message(e)) from None
        except Exception as e:
            # A broken file, in whatever words the plugin had: one line, with its type.
            text = " ".join(str(e).split())
            raise ImageBroken(f"broken image data ({type(e).__name__}{': ' + text if text else ''})") from None
