"""Provenance: every PNG and EXR rt writes records rt's version, the scene hash, seed, spp,
size, render time and settings (PNG text chunks, EXR header attributes); `rt info` prints it.
The files are read back here with Pillow and OpenEXR directly, not with rt's reader."""
from __future__ import annotations

import hashlib
import json
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from raytracer import __version__

ROOT = Path(__file__).resolve().parent.parent
DEMO = ROOT / "scenes" / "demo.lua"


def _expected_scene_hash(files: list[Path]) -> str:
    digests = [hashlib.sha256(f.read_bytes()).hexdigest() for f in files]
    return hashlib.sha256("\n".join(digests).encode()).hexdigest()


def _demo_files() -> list[Path]:
    meshes = ROOT / "scenes" / "meshes"
    return [DEMO, meshes / "vase.obj", meshes / "torus.obj", meshes / "ico.obj"]   # in the order read


def _check(meta: dict, *, size: str, spp: str, seed: str):
    assert meta["rt.version"] == __version__
    assert meta["rt.scene_hash"] == _expected_scene_hash(_demo_files())
    assert (meta["rt.size"], meta["rt.spp"], meta["rt.seed"]) == (size, spp, seed)
    assert 0 < float(meta["rt.render_time"]) < 60
    settings = json.loads(meta["rt.settings"])
    assert settings["overrides"]["width"] == int(size.split("x")[0])
    assert settings["options"] == {"spp": 4}   # the script's 11th argument


def test_png_text_chunks(tmp_path, run_rt):
    out = tmp_path / "d.png"
    assert run_rt(DEMO, "--size", "32x24", "--seed", "5", "-o", out, "-q", cwd=tmp_path).returncode == 0
    with Image.open(out) as im:
        text = dict(im.text)
    assert text["Software"] == f"rt {__version__}"
    _check(text, size="32x24", spp="4", seed="5")
    assert text["rt.scene"] == str(DEMO)


def test_exr_header_attributes(tmp_path, run_rt):
    import OpenEXR
    out = tmp_path / "d.exr"
    assert run_rt(DEMO, "--size", "20x10", "--spp", "2", "-o", out, "-q", cwd=tmp_path).returncode == 0
    header = OpenEXR.File(str(out)).header()
    _check({k: v for k, v in header.items() if isinstance(v, str)}, size="20x10", spp="2", seed="0")


def test_api_output_carries_provenance_too(tmp_path):
    import raytracer
    raytracer.render(DEMO, size=(16, 16), spp=1, output=tmp_path / "api.png")
    with Image.open(tmp_path / "api.png") as im:
        _check(dict(im.text), size="16x16", spp="1", seed="0")


def test_metadata_does_not_change_the_pixels(tmp_path):
    from raytracer.imageio.write import write_image
    rgb = np.random.default_rng(1).random((5, 7, 3), dtype=np.float32)
    write_image(tmp_path / "a.png", rgb)
    write_image(tmp_path / "b.png", rgb, metadata={"rt.version": "x", "rt.scene": "naïve ☃ scene.lua"})
    a, b = (np.asarray(Image.open(tmp_path / n)) for n in ("a.png", "b.png"))
    assert np.array_equal(a, b)
    with Image.open(tmp_path / "b.png") as im:
        assert im.text["rt.scene"] == "naïve ☃ scene.lua"   # iTXt for text outside Latin-1


@pytest.mark.slow
def test_rt_info_prints_every_key(tmp_path, run_rt):
    out = tmp_path / "d.png"
    run_rt(DEMO, "--size", "16x16", "-o", out, "-q", cwd=tmp_path)
    proc = run_rt("info", out, cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    rows = dict(line.split(None, 1) for line in proc.stdout.splitlines())
    assert rows["version"] == __version__ and rows["size"] == "16x16" and rows["spp"] == "4"
    assert rows["scene_hash"] == _expected_scene_hash(_demo_files())
    for key in ("seed", "render_time", "frame", "time", "frames", "settings", "scene"):
        assert key in rows
    as_json = json.loads(run_rt("info", "--json", out, cwd=tmp_path).stdout)
    assert as_json["spp"] == 4 and as_json["image"] == str(out)   # types: tests/test_info_types.py


@pytest.mark.slow
def test_rt_info_without_provenance_or_file(tmp_path, run_rt):
    plain = tmp_path / "plain.png"
    Image.new("RGB", (2, 2)).save(plain)
    proc = run_rt("info", plain, cwd=tmp_path)
    assert proc.returncode == 1 and "no rt provenance recorded" in proc.stderr
    proc = run_rt("info", tmp_path / "missing.png", cwd=tmp_path)
    assert proc.returncode == 2 and proc.stderr.strip() == f"{tmp_path / 'missing.png'}: no such image file"
    (tmp_path / "notimage.png").write_text("hello")
    proc = run_rt("info", tmp_path / "notimage.png", cwd=tmp_path)
    assert proc.returncode == 2 and "not a readable PNG or EXR image" in proc.stderr
    assert proc.stderr.count("\n") == 1 and "Traceback" not in proc.stderr


@pytest.mark.parametrize("frame", [2, 9])
def test_animation_frames_are_recorded(tmp_path, run_rt, frame):
    spin = ROOT / "scenes" / "animation" / "spin.lua"
    run_rt(spin, "--frames", f"{frame}-{frame}", "--fps", "4", "--size", "8x6", "-o", "s_%d.png", "-q",
           "--allow-read", str(ROOT / "scenes"), cwd=tmp_path)   # spin.lua reads ../meshes/torus.obj
    with Image.open(tmp_path / f"s_{frame}.png") as im:
        assert im.text["rt.frame"] == str(frame) and im.text["rt.time"] == str((frame - 1) / 4)
