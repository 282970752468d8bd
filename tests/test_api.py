"""The Python API: raytracer.render() returns the image as an array and writes a file only
when asked; raytracer.load() returns the scene with the files it read; render_job(rows=)
renders a band of rows identical to the same rows of a full render."""
from __future__ import annotations

import hashlib
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

import raytracer
from raytracer.errors import RtError

ROOT = Path(__file__).resolve().parent.parent
SCENES = ROOT / "scenes"

MODULE_SCENE = """\
local lib = require('lib')
local root = gr.node('root')
local m = gr.mesh('ico', 'ico.obj')
m:set_material(gr.material({0.7, 0.6, 0.2}, {0.3, 0.3, 0.3}, 20))
root:add_child(m)
local s = gr.sphere('s')
s:translate(lib.x, 0, 0)
root:add_child(s)
gr.render(root, 'mod.png', 24, 16, {0, 0, 6}, {0, 0, -1}, {0, 1, 0}, 50, {0.3, 0.3, 0.3},
          {gr.light({2, 3, 5}, {0.9, 0.9, 0.9}, {1, 0, 0})})
"""


@pytest.fixture
def module_scene(write, tmp_path):
    write("lib.lua", "return {x = 1.5}\n")
    (tmp_path / "ico.obj").write_bytes((SCENES / "meshes" / "ico.obj").read_bytes())
    return write("mod.lua", MODULE_SCENE)


def test_render_returns_linear_float_image_and_writes_nothing(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    img = raytracer.render(SCENES / "primitives.lua", size=(48, 27))
    assert isinstance(img, np.ndarray) and img.dtype == np.float32 and img.shape == (27, 48, 3)
    assert list(tmp_path.iterdir()) == []
    # The same pixels the CLI writes (PNG: clamp, no gamma, 8 bits).
    raytracer.render(SCENES / "primitives.lua", size=(48, 27), output=tmp_path / "p.png")
    png = np.asarray(Image.open(tmp_path / "p.png").convert("RGB"), dtype=np.int32)
    expected = np.floor(np.clip(img, 0, 1) * 255 + 0.5).astype(np.int32)
    assert np.array_equal(png, expected)


def test_overrides_change_what_they_say(tmp_path):
    a = raytracer.render(SCENES / "demo.lua", size="40x30", spp=4, seed=0)
    b = raytracer.render(SCENES / "demo.lua", width=40, height=30, spp=4, seed=1)
    assert a.shape == b.shape == (30, 40, 3)
    assert not np.array_equal(a, b), "another seed moves the jitter"
    c = raytracer.render(SCENES / "demo.lua", size=(40, 30), spp=4, seed=0, threads=1)
    assert np.array_equal(a, c), "threads never change the image"


def test_unknown_override_names_the_close_one():
    with pytest.raises(TypeError, match=r"unknown setting 'sppp'.*did you mean 'spp'"):
        raytracer.render(SCENES / "demo.lua", sppp=4)


def test_a_bad_size_string_is_a_value_error():
    with pytest.raises(ValueError, match="size: expected WIDTHxHEIGHT with both at least 1, like 512x384, got '0x4'"):
        raytracer.render(SCENES / "demo.lua", size="0x4")


def test_output_must_be_png_or_exr(tmp_path):
    with pytest.raises(RtError, match="ending in .png or .exr"):
        raytracer.render(SCENES / "demo.lua", size=(8, 8), output=tmp_path / "x.jpg")


def test_load_reports_every_file_read_and_their_hash(module_scene):
    scene = raytracer.load(module_scene)
    assert len(scene) == 1 and scene[0].width == 24
    names = [Path(f).name for f in scene.files]
    assert names == ["mod.lua", "lib.lua", "ico.obj"]
    digests = [hashlib.sha256(Path(f).read_bytes()).hexdigest() for f in scene.files]
    assert scene.scene_hash == hashlib.sha256("\n".join(digests).encode()).hexdigest()
    assert scene.globals == {"frame": 1, "frames": 1, "time": 0.0}


def test_scene_hash_follows_the_contents_of_modules_and_meshes(module_scene):
    before = raytracer.load(module_scene).scene_hash
    lib = module_scene.parent / "lib.lua"
    lib.write_text("return {x = 1.25}\n")
    after_lib = raytracer.load(module_scene).scene_hash
    obj = module_scene.parent / "ico.obj"
    obj.write_text(obj.read_text() + "\n# an edit\n")
    after_obj = raytracer.load(module_scene).scene_hash
    assert len({before, after_lib, after_obj}) == 3


def test_render_accepts_a_loaded_scene(module_scene):
    scene = raytracer.load(module_scene)
    assert np.array_equal(raytracer.render(scene), raytracer.render(module_scene))
    with pytest.raises(IndexError):
        raytracer.render(scene, index=1)


def test_render_errors_are_located(write):
    bad = write("bad.lua", "gr.sphere(5)\n")
    with pytest.raises(RtError) as e:
        raytracer.render(bad)
    assert str(e.value).startswith(f"{bad}:1: gr.sphere")


@pytest.mark.parametrize("rows", [(0, 7), (7, 19), (19, 40), (0, 40)])
def test_a_band_of_rows_equals_those_rows_of_a_full_render(rows):
    from raytracer.driver import RenderSettings, render_job
    job = raytracer.load(SCENES / "demo.lua")[0]
    s = RenderSettings(width=33, height=40, spp=5, seed=3)
    full = render_job(job, s).image
    band = render_job(job, s, rows=rows)
    assert band.image.shape == (rows[1] - rows[0], 33, 3) and band.height == rows[1] - rows[0]
    assert band.complete
    assert np.array_equal(band.image, full[rows[0]:rows[1]])


def test_rows_outside_the_image_are_refused():
    from raytracer.driver import RenderSettings, render_job
    job = raytracer.load(SCENES / "demo.lua")[0]
    for rows in [(0, 41), (5, 5), (-1, 3)]:
        with pytest.raises(ValueError):
            render_job(job, RenderSettings(width=8, height=40), rows=rows)
