"""Golden-image tests for users' own scenes:

    from raytracer.regress import assert_image_matches
    def test_my_scene(tmp_path):
        img = raytracer.render("scenes/my.lua", size=(128, 96))
        assert_image_matches(img, "tests/refs/my.png", flip=0.02)

A missing or differing reference fails the test. `pytest --update-refs` (the pytest plugin
rt installs, raytracer/regress/pytest_plugin.py) writes the image as the new reference
instead, and only then; so does RT_UPDATE_REFS=1 outside pytest. On a failure the FLIP heat
map is written next to the temporary folder named in the message.
"""
from __future__ import annotations

import os
import shutil
import tempfile
import warnings
from pathlib import Path

import numpy as np

from raytracer.errors import RtError
from raytracer.imageio.write import write_image
from raytracer.regress.metrics import compare

# Set by the pytest plugin's --update-refs (or RT_UPDATE_REFS=1).
UPDATE_REFS = False


def updating() -> bool:
    return UPDATE_REFS or os.environ.get("RT_UPDATE_REFS", "") not in ("", "0")


class ImageMismatch(AssertionError):
    pass


def _write_reference(img, ref: Path) -> None:
    ref.parent.mkdir(parents=True, exist_ok=True)
    if isinstance(img, (str, Path)):
        shutil.copyfile(img, ref)
    else:
        write_image(ref, np.asarray(img, dtype=np.float32))


def assert_image_matches(img, ref: str | Path, flip: float = 0.02, *, heatmap_dir: str | Path | None = None):
    """Fail unless `img` (a path, or an (H, W, 3) linear image as render() returns) has a
    mean FLIP error of at most `flip` against the reference file `ref`. Returns the
    ImageDiff (None when the reference was just written)."""
    ref = Path(ref)
    if not ref.is_file():
        if updating():
            _write_reference(img, ref)
            warnings.warn(f"wrote the missing reference {ref}", stacklevel=2)
            return None
        raise ImageMismatch(f"reference {ref} does not exist; run pytest with --update-refs to create it "
                            f"from this image (then look at it before committing it)")
    folder = Path(heatmap_dir) if heatmap_dir else Path(tempfile.gettempdir()) / "rt-diffs"
    folder.mkdir(parents=True, exist_ok=True)
    heatmap = folder / f"{ref.stem}-flip.png"
    try:
        d = compare(ref, img, heatmap=heatmap)
    except RtError as e:   # e.g. a size mismatch: the reference is just as out of date
        if updating():
            _write_reference(img, ref)
            warnings.warn(f"rewrote the reference {ref} ({e})", stacklevel=2)
            return None
        raise ImageMismatch(f"{ref}: {e}") from None
    if d.flip > flip:
        if updating():
            _write_reference(img, ref)
            warnings.warn(f"rewrote the reference {ref} (mean FLIP was {d.flip:.5f} > {flip})", stacklevel=2)
            return None
        raise ImageMismatch(f"{ref.name}: mean FLIP {d.flip:.5f} > {flip}; " + "; ".join(d.lines()[1:])
                            + f"; heat map {heatmap}")
    heatmap.unlink(missing_ok=True)
    return d
