"""atheris target for rt's image readers: texture images (raytracer/textures/image.py:
read_image and the mip pyramid), environment images (raytracer/imageio/read.py) and the
provenance reader of `rt info` (raytracer/imageio/metadata.py), over PNG, JPEG and EXR bytes.

Any input must end in an image or in the readers' own one-line errors (ImageError,
SceneError, RtError); any other exception, a message of several lines, or a crash is a bug.
Run by tests/fuzz/run.sh (`python tests/fuzz/image_fuzzer.py CORPUS_DIR... -max_total_time=60`);
the seeds are tests/fuzz/images/. Coverage is Python's (rt's readers and Pillow's plugins,
instrumented on import); the C decoders under them run uninstrumented.

RT_MEMORY_LIMIT keeps a small file that claims a large image (a decompression bomb under
Pillow's own limit) from taking gigabytes: it is refused by rt's memory estimate instead."""
from __future__ import annotations

import os
import sys
import tempfile
from pathlib import Path

import atheris

os.environ.setdefault("RT_MEMORY_LIMIT", "512M")

with atheris.instrument_imports(include=["raytracer", "PIL"]):
    from PIL import Image, JpegImagePlugin, PngImagePlugin  # noqa: F401  (imported here to be instrumented)

    from raytracer.errors import RtError
    from raytracer.imageio.metadata import format_metadata, read_metadata, typed
    from raytracer.imageio.read import read_environment
    from raytracer.textures.image import ImageError, mip_pyramid, read_image

WORK = Path(tempfile.mkdtemp(prefix="rt-image-fuzz-"))
MAGIC = {b"\x89PNG": ".png", b"\xff\xd8": ".jpg", b"\x76\x2f\x31\x01": ".exr"}


def suffix_of(data: bytes) -> str:
    for magic, suffix in MAGIC.items():
        if data.startswith(magic):
            return suffix
    return (".png", ".jpg", ".exr")[len(data) % 3]


def one_line(e: Exception) -> None:
    text = str(e)
    if "\n" in text.strip() or not text.strip():
        raise AssertionError(f"{type(e).__name__} without a one-line message: {text!r}")


def TestOneInput(data: bytes) -> None:
    path = WORK / f"in{suffix_of(data)}"
    path.write_bytes(data)
    try:
        image = read_image(path, decode_srgb=bool(len(data) & 1))
        assert image.ndim == 3 and image.shape[2] == 3 and image.dtype.name == "float32", image.shape
        if image.size <= 1 << 16:
            mip_pyramid(image)
    except ImageError as e:
        one_line(e)
    try:
        read_environment(str(path))
    except RtError as e:
        one_line(e)
    try:
        meta = read_metadata(path)
        typed(meta)
        if meta:
            format_metadata(meta)
    except RtError as e:
        one_line(e)


if __name__ == "__main__":
    atheris.Setup(sys.argv, TestOneInput)
    atheris.Fuzz()
