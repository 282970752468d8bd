"""Writing images (issue 14, class 8): a SIGKILL during a write leaves `.NAME.PID.tmp`
beside the image; the next write of that image removes it (its process is gone), and
leaves a live process's alone. OpenEXR's own write errors (a full disk) are one line."""
from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pytest

from raytracer.errors import RtError
from raytracer.imageio.write import write_image


def dead_pid() -> int:
    p = subprocess.Popen([sys.executable, "-c", "pass"])
    p.wait()
    return p.pid   # gone (and pid reuse within this test is vanishingly unlikely)


@pytest.mark.parametrize("suffix", [".png", ".exr"])
def test_a_killed_writers_temporary_is_removed_and_a_live_ones_kept(tmp_path, suffix):
    out = tmp_path / f"img{suffix}"
    stale = tmp_path / f".{out.name}.{dead_pid()}.tmp"
    live = tmp_path / f".{out.name}.{os.getppid()}.tmp"
    other = tmp_path / f".other{suffix}.{dead_pid()}.tmp"
    for f in (stale, live, other):
        f.write_bytes(b"half an image")
    write_image(out, np.zeros((4, 4, 3), np.float32))
    assert out.is_file() and not stale.exists()
    assert live.exists() and other.exists()   # another process's write, another image's file


def test_an_openexr_write_error_is_one_line(tmp_path, monkeypatch):
    import OpenEXR

    class Failing:
        def __init__(self, *a):
            pass

        def __enter__(self):
            return self

        def __exit__(self, *a):
            return False

        def write(self, name):
            raise RuntimeError("Cannot write image file: No space left on device\nmore detail")

    monkeypatch.setattr(OpenEXR, "File", Failing)
    out = tmp_path / "x.exr"
    with pytest.raises(RtError) as e:
        write_image(out, np.zeros((4, 4, 3), np.float32))
    assert str(e.value) == f"cannot write '{out}': Cannot write image file: No space left on device"
    assert not out.exists() and not list(tmp_path.iterdir())
