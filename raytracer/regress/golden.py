"""Golden-image tests for users' own scenes:

    from raytracer.regress import assert_image_matches
    def test_my_scene(tmp_path):
        img = raytracer.render("scenes/my.lua", size=(128, 96))
        assert_image_matches(img, "tests/refs/my.png", flip=0.02)

A missing or differing reference fails the test with one line: the mean FLIP error, the
threshold and the paths of the reference, of the image rendered (saved for the purpose) and of
the FLIP heat map. `RT_UPDATE_REFS=1`, or `pytest --update-refs` with rt's pytest plugin
loaded (raytracer/regress/pytest_plugin.py), writes the image as the new reference instead,
and only then.
"""
from __future__ import annotations

import functools
import hashlib
import os
import shutil
import sys
import tempfile
import warnings
from pathlib import Path

import numpy as np

from raytracer.errors import RtError
from raytracer.imageio.write import write_image
from raytracer.regress.metrics import ImageDiff, compare

# Set by the pytest plugin's --update-refs (or RT_UPDATE_REFS=1).
UPDATE_REFS = False
# Set when the pytest plugin is loaded: then --update-refs is there to be suggested.
PLUGIN_LOADED = False


def updating() -> bool:
    return UPDATE_REFS or os.environ.get("RT_UPDATE_REFS", "") not in ("", "0")


class ImageMismatch(AssertionError):
    """An image that does not match its reference. `diff` is the ImageDiff (None when there
    was nothing to compare), `image` and `heatmap` the files saved for a look (or None)."""

    def __init__(self, message: str, diff: ImageDiff | None = None, image: Path | None = None,
                 heatmap: Path | None = None):
        super().__init__(message)
        self.diff, self.image, self.heatmap = diff, image, heatmap


@functools.cache
def _pytest_mismatch() -> type:
    """ImageMismatch that is also pytest's own failure outcome with pytrace=False (what
    pytest.fail(msg, pytrace=False) raises), so pytest reports the message alone instead of
    the source of the test and of this module: the line is the whole story."""
    import pytest  # deferred: pytest is in sys.modules already when this runs (see _mismatch)

    class PytestImageMismatch(pytest.fail.Exception, ImageMismatch):
        def __init__(self, message: str, diff=None, image=None, heatmap=None):
            pytest.fail.Exception.__init__(self, message, pytrace=False)
            self.diff, self.image, self.heatmap = diff, image, heatmap

    PytestImageMismatch.__name__ = PytestImageMismatch.__qualname__ = "ImageMismatch"
    PytestImageMismatch.__module__ = "raytracer.regress"
    return PytestImageMismatch


def _mismatch(message: str, **kw) -> ImageMismatch:
    # Outside pytest (a script, unittest) a plain AssertionError subclass.
    cls = _pytest_mismatch() if "pytest" in sys.modules else ImageMismatch
    return cls(message, **kw)


def _how_to_update() -> str:
    if PLUGIN_LOADED:
        return "run pytest with --update-refs"
    return ("run with RT_UPDATE_REFS=1 (or load rt's pytest plugin for --update-refs: "
            "pytest_plugins = ['raytracer.regress.pytest_plugin'] in conftest.py)")


def _write_reference(img, ref: Path) -> None:
    ref.parent.mkdir(parents=True, exist_ok=True)
    if isinstance(img, (str, Path)):
        shutil.copyfile(img, ref)
    else:
        write_image(ref, np.asarray(img, dtype=np.float32))


def saved_names(ref: Path, img, folder: Path) -> tuple[Path, Path]:
    """Where a failure leaves the image it rendered and the FLIP heat map, in `folder`. The
    names carry the reference's stem and a hash of its full path, so references of one name
    in different folders (tests/a/refs/x.png, tests/b/refs/x.png) keep their own files, and a
    reference failing again overwrites its own."""
    tag = hashlib.sha256(str(ref.resolve()).encode()).hexdigest()[:8]
    if isinstance(img, (str, Path)):
        suffix = Path(img).suffix.lower() or ".png"
    else:   # an array is saved as compared: linear EXR against an EXR, else rt's PNG
        suffix = ".exr" if ref.suffix.lower() == ".exr" else ".png"
    return folder / f"{ref.stem}-{tag}-image{suffix}", folder / f"{ref.stem}-{tag}-flip.png"


def _saveable(img) -> bool:
    if isinstance(img, (str, Path)):
        return Path(img).is_file()
    a = np.asarray(img)
    return a.ndim == 3 and a.shape[2] == 3


def _save_image(img, path: Path) -> Path:
    if isinstance(img, (str, Path)):
        shutil.copyfile(img, path)
    else:
        write_image(path, np.asarray(img, dtype=np.float32))
    return path


def assert_image_matches(img, ref: str | Path, flip: float = 0.02, *, heatmap_dir: str | Path | None = None):
    """Fail unless `img` (a path, or an (H, W, 3) linear image as render() returns) has a
    mean FLIP error of at most `flip` against the reference file `ref`. Returns the
    ImageDiff (None when the reference was just written). On a failure the image and the
    heat map are saved in `heatmap_dir` (default $TMPDIR/rt-diffs)."""
    __tracebackhide__ = True   # pytest: a failure shows the test's line, not this function's source
    ref = Path(ref)
    if not ref.is_file():
        if updating():
            _write_reference(img, ref)
            warnings.warn(f"wrote the missing reference {ref}", stacklevel=2)
            return None
        raise _mismatch(f"reference {ref} does not exist; {_how_to_update()} to create it from this "
                        f"image (then look at it before committing it)")
    folder = Path(heatmap_dir) if heatmap_dir else Path(tempfile.gettempdir()) / "rt-diffs"
    folder.mkdir(parents=True, exist_ok=True)
    saved, heatmap = saved_names(ref, img, folder)
    try:
        d = compare(ref, img, heatmap=heatmap)
    except RtError as e:   # e.g. a size mismatch: the reference is just as out of date
        if updating():
            _write_reference(img, ref)
            warnings.warn(f"rewrote the reference {ref} ({e})", stacklevel=2)
            return None
        image = _save_image(img, saved) if _saveable(img) else None
        raise _mismatch(f"{ref}: {e}" + (f"; image {image}" if image else ""), image=image) from None
    if d.flip > flip:
        if updating():
            _write_reference(img, ref)
            warnings.warn(f"rewrote the reference {ref} (mean FLIP was {d.flip:.5f} > {flip})", stacklevel=2)
            return None
        _save_image(img, saved)
        raise _mismatch(f"mean FLIP {d.flip:.5f} > {flip}: reference {ref}, image {saved}, heat map {heatmap}",
                        diff=d, image=saved, heatmap=heatmap)
    heatmap.unlink(missing_ok=True)
    saved.unlink(missing_ok=True)   # from an earlier failure of the same reference
    return d
