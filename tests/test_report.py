"""`rt batch --report`: one self-contained HTML contact sheet, checked as a browser shows it
(Debian's chromium, headless, screenshot) and as HTML."""
from __future__ import annotations

import base64
import io
import os
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

CHROMIUM = shutil.which("chromium") or ("/usr/bin/chromium" if Path("/usr/bin/chromium").exists() else None)

# An empty scene with a pure magenta background renders a flat magenta image; a flat green
# image is the wrong "reference" of the second job, which must show as failed.
FLAT = """\
gr.render(gr.node('empty'), 'flat.png', 40, 30, {0, 0, 5}, {0, 0, -1}, {0, 1, 0}, 40, {0, 0, 0}, {},
          {background = {%s}})
"""
MANIFEST = """\
[[job]]
name = "magenta"
scene = "magenta.lua"
output = "out/magenta.png"
reference = "refs/magenta.png"

[[job]]
name = "wrong"
scene = "magenta.lua"
output = "out/wrong.png"
reference = "refs/green.png"
"""


@pytest.fixture
def batch(write, tmp_path):
    write("magenta.lua", FLAT % "1, 0, 1")
    (tmp_path / "refs").mkdir()
    Image.new("RGB", (40, 30), (255, 0, 255)).save(tmp_path / "refs" / "magenta.png")
    Image.new("RGB", (40, 30), (0, 255, 0)).save(tmp_path / "refs" / "green.png")
    return write("jobs.toml", MANIFEST)


def _run_batch(batch, tmp_path, run_rt) -> Path:
    report = tmp_path / "report.html"
    proc = run_rt("batch", batch, "--report", report, cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    return report


@pytest.mark.slow
def test_report_is_one_self_contained_file(batch, tmp_path, run_rt):
    html = _run_batch(batch, tmp_path, run_rt).read_text()
    uris = re.findall(r'src="data:image/png;base64,([^"]+)"', html)
    # two cards: image, reference, heat map each
    assert len(uris) == 6
    assert not re.search(r'src="(?!data:)', html), "nothing is loaded from outside the file"
    first = np.asarray(Image.open(io.BytesIO(base64.b64decode(uris[0]))).convert("RGB"))
    assert first.shape == (30, 40, 3) and (first == [255, 0, 255]).all()
    assert html.count('class="badge pass"') == 1 and html.count('class="badge failed"') == 1
    assert "FLIP 0.0000" in html and "out/magenta.png" in html and "2 rendered now, 0 up to date" in html
    # A second run: both up to date, the report says so.
    html2 = _run_batch(batch, tmp_path, run_rt).read_text()
    assert html2.count('class="badge uptodate"') == 2 and "0 rendered now, 2 up to date" in html2


@pytest.mark.slow
def test_report_folder_is_created_and_a_bad_name_refused(batch, tmp_path, run_rt):
    proc = run_rt("batch", batch, "--report", tmp_path / "new" / "sheet.html", "-q", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert (tmp_path / "new" / "sheet.html").read_text().startswith("<!DOCTYPE html>")
    proc = run_rt("batch", batch, "--report", "sheet.txt", cwd=tmp_path)
    assert proc.returncode == 2
    assert proc.stderr == "rt: --report: a file name ending in .html expected, got 'sheet.txt'\n"


@pytest.mark.slow
@pytest.mark.skipif(CHROMIUM is None, reason="Debian's chromium is not installed (install.sh --test installs it)")
def test_report_renders_in_headless_chromium(batch, tmp_path, run_rt):
    report = _run_batch(batch, tmp_path, run_rt)
    shot = tmp_path / "shot.png"
    profile = tmp_path / "chromium-profile"
    proc = subprocess.run([CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
                           "--no-first-run", "--disable-background-networking", "--disable-component-update",
                           "--disable-sync", f"--user-data-dir={profile}", "--window-size=1000,700",
                           "--hide-scrollbars", f"--screenshot={shot}", report.as_uri()],
                          capture_output=True, text=True, timeout=90, check=False)
    assert shot.is_file(), proc.stderr
    if os.environ.get("RT_KEEP_SCREENSHOT"):   # to look at it: RT_KEEP_SCREENSHOT=/tmp/shot.png
        shutil.copyfile(shot, os.environ["RT_KEEP_SCREENSHOT"])
    px = np.asarray(Image.open(shot).convert("RGB"), dtype=np.int32)
    assert px.shape == (700, 1000, 3)

    def count(rgb, tol=8):
        return int((np.abs(px - rgb).max(axis=2) <= tol).sum())

    # Three magenta thumbnails (two outputs, one reference) at 40x30 CSS pixels each, the
    # green reference of the failing card, the red border of that card, the green badge.
    assert count((255, 0, 255), tol=2) >= 3 * 40 * 30 * 0.95
    assert count((0, 255, 0), tol=2) >= 40 * 30 * 0.95
    assert count((0xc0, 0x39, 0x2b)) > 200           # the FAIL card's border and badge
    assert count((0x27, 0xae, 0x60)) > 50            # the pass badge
    # the page background, i.e. the page was laid out and painted, not blank
    assert count((0xf4, 0xf4, 0xf4), tol=1) > 0.3 * px.shape[0] * px.shape[1]
