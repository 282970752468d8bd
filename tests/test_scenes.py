"""End-to-end tests of the bundled scenes: each scene in scenes/ is rendered through the
CLI (a subprocess, as a user runs it) at a small size and compared with its reference
image in tests/refs/ by the mean NVIDIA FLIP error. How the references were made and
how to regenerate them: tests/refs/README.md (or `pytest --update-refs`, which rewrites
only the references that no longer match).

The FLIP threshold was chosen by measurement (see tests/refs/README.md): a re-render of
the same scene scores 0; perturbations far larger than float rounding (eye moved 1e-3)
stay under 0.008; deliberate mistakes score well above it (a light moved 0.5 units
0.039, moved 2 units 0.10, the mirror sphere made plain 0.062, another scene 0.37).
"""
from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from raytracer.regress import assert_image_matches, compare

ROOT = Path(__file__).resolve().parent.parent
SCENES = ROOT / "scenes"
REFS = Path(__file__).resolve().parent / "refs"

FLIP_THRESHOLD = 0.02

# Reference size of each scene (its own aspect ratio, small enough to render in a blink)
# and the reference images it produces: with -o OUT and several gr.render calls the CLI
# writes OUT-1.png, OUT-2.png, ...
REF_SIZES = {
    "demo": "128x128",
    "primitives": "192x108",
    "hierarchy": "96x120",
    "instancing": "144x96",
    "mirrors": "160x120",
    "two_views": "160x120",
    "shapes": "192x144",     # the modelling scenes (more of their tests: tests/test_modelling_scenes.py)
    "csg": "192x144",
    "dof": "160x90",
    "environment": "160x80",
    "cameras": "96x64",
    "soft_shadows": "160x80",
    # more tests of these: tests/test_shading_scenes.py, test_distribution_scenes.py, test_motion.py
    "glass": "192x108",
    "textures": "192x108",
    "bumps": "192x108",
    "showcase": "256x144",
    "area_light": "160x100",
    "emitters": "160x100",
    "glossy": "180x100",
    "motion_blur": "160x90",
    "caustics": "160x120",   # photon mapping (more tests: tests/test_photon.py)
    "blob": "192x128",       # metaballs (more tests: tests/test_blob.py)
    "cornell": "64x64",      # path traced, 64 spp; against a converged render: tests/test_cornell.py
    "cornell_medium": "64x64",   # a medium in the box (tests/test_media.py; against Mitsuba: benchmarks/media.py)
    "cornell_lamp": "64x64",     # BDPT, lit by way of the ceiling (benchmarks/bdpt_wins.py)
    "procedural": "256x144",  # the rt.* Lua modules (more tests: tests/test_procedural.py)
    "implicit": "192x120",   # sampled fields (more tests: tests/test_implicit.py)
    "teapot": "192x120",     # Bezier patches (more tests: tests/test_bezier.py)
    "modelling": "256x144",  # the modelling chapter's surfaces and modules together
    "fog": "160x100",        # Whitted's light shafts and smoky glass (more tests: tests/test_media_grids.py)
    "smoke": "96x96",        # a density grid file, path traced (more tests: tests/test_media_grids.py)
    "subdivision": "256x144",  # subdivision surfaces (more tests: tests/test_subdivision.py)
    "npr": "192x120",        # cel shading and outlines (more tests: tests/test_npr.py)
    "volume": "256x144",     # direct volume rendering of a CT-like phantom (more tests: tests/test_volume.py)
}
REF_IMAGES = {name: [f"{name}.png"] for name in REF_SIZES}
REF_IMAGES["two_views"] = ["two_views-1.png", "two_views-2.png"]
REF_IMAGES["cameras"] = [f"cameras-{i}.png" for i in range(1, 6)]
REF_IMAGES["soft_shadows"] = ["soft_shadows-1.png", "soft_shadows-2.png"]


# -- helpers ---------------------------------------------------------------------------
def rt(*args, cwd: Path | None = None) -> subprocess.CompletedProcess:
    """Run the CLI; fail the test with its stderr when it does not exit 0."""
    cmd = [sys.executable, "-m", "raytracer", *map(str, args), "--quiet"]
    proc = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, f"{' '.join(cmd)} exited {proc.returncode}:\n{proc.stderr}"
    return proc


def load_png(path: Path) -> np.ndarray:
    """(H, W, 3) float32 in [0, 1]."""
    with Image.open(path) as im:
        return np.asarray(im.convert("RGB"), dtype=np.float32) / 255.0


def mean_flip(reference: Path, test: Path) -> float:
    return compare(reference, test).flip


def render_scene(name: str, out: Path, *extra) -> Path:
    """Render scenes/NAME.lua at its reference size to `out` (extra: more rt flags)."""
    rt(SCENES / f"{name}.lua", "--size", REF_SIZES[name], "-o", out, *extra)
    return out


def render_at_ref_size(name: str, out_dir: Path) -> list[Path]:
    """Render scenes/NAME.lua at its reference size into out_dir; the files it wrote."""
    render_scene(name, out_dir / f"{name}.png")
    return [out_dir / f for f in REF_IMAGES[name]]


# -- the scenes against their references -----------------------------------------------
@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(REF_SIZES))
def test_scene_matches_reference(name, tmp_path):
    for out in render_at_ref_size(name, tmp_path):
        assert out.is_file(), f"{out.name} was not written"
        # pytest --update-refs rewrites a reference that no longer matches (look at it after)
        assert_image_matches(out, REFS / out.name, flip=FLIP_THRESHOLD)


@pytest.mark.slow
def test_flip_threshold_discriminates(tmp_path):
    """A deliberately wrong render (primitives.lua with its white light moved 2 units)
    is far above the threshold, and so is a different scene of the same size."""
    text = (SCENES / "primitives.lua").read_text()
    assert "gr.light({-2, 7, 5}" in text
    wrong = tmp_path / "primitives_moved_light.lua"
    wrong.write_text(text.replace("gr.light({-2, 7, 5}", "gr.light({0, 7, 5}"))
    out = tmp_path / "moved.png"
    rt(wrong, "--size", REF_SIZES["primitives"], "-o", out, "--asset-path", SCENES)
    assert mean_flip(REFS / "primitives.png", out) > 3 * FLIP_THRESHOLD
    assert mean_flip(REFS / "mirrors.png", REFS / "two_views-1.png") > 10 * FLIP_THRESHOLD


def test_every_scene_has_a_reference():
    scenes = sorted(p.stem for p in SCENES.glob("*.lua"))
    assert scenes == sorted(REF_SIZES)
    for files in REF_IMAGES.values():
        for f in files:
            assert (REFS / f).is_file(), f"missing reference {f}"


def test_scenes_use_every_classic_call():
    """Together the bundled scenes exercise the whole classic gr API."""
    text = "\n".join(p.read_text() for p in SCENES.glob("*.lua"))
    for call in ["gr.node(", "gr.joint(", "gr.sphere(", "gr.cube(", "gr.nh_sphere(", "gr.nh_box(",
                 "gr.mesh(", "gr.material(", "gr.light(", "gr.render(", ":add_child(",
                 ":set_material(", ":rotate(", ":scale(", ":translate(", "table.unpack("]:
        assert call in text, f"no scene uses {call}"
    assert re.search(r":rotate\('[XYZ]'", text) and re.search(r":rotate\('[xyz]'", text), "both axis cases"
    num = r"-?[\d.]+"
    assert re.search(rf"gr\.material\(\{{[^}}]*\}}, \{{[^}}]*\}}, {num}, ", text), "no 4-argument material"
    falloffs = re.findall(rf"gr\.light\([^\n]*\{{({num}), ({num}), ({num})\}}\)", text)
    assert any(float(c1) > 0 or float(c2) > 0 for _, c1, c2 in falloffs), "no light with c1 or c2 > 0"


# -- several renders, output names -----------------------------------------------------
def test_two_render_scene_writes_both_named_files(tmp_path):
    """Without -o, the names in the script, relative to the current directory."""
    rt(SCENES / "two_views.lua", "--size", "32x24", cwd=tmp_path)
    written = sorted(p.name for p in tmp_path.iterdir())
    assert written == ["two_views_front.png", "two_views_top.png"]
    front, top = (load_png(tmp_path / n) for n in written)
    assert front.shape == top.shape == (24, 32, 3)
    assert np.abs(front - top).mean() > 0.02, "the two views should differ"


def test_output_option_numbers_several_renders(tmp_path):
    rt(SCENES / "two_views.lua", "--size", "32x24", "-o", tmp_path / "OUT.png")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["OUT-1.png", "OUT-2.png"]


@pytest.mark.slow
def test_size_1x1(tmp_path):
    """One pixel, through the centre of the view: the centre pixel of an odd-sized render
    (primitives.lua is classic: one ray through each pixel centre)."""
    rt(SCENES / "primitives.lua", "--size", "1x1", "-o", tmp_path / "one.png")
    rt(SCENES / "primitives.lua", "--size", "33x33", "-o", tmp_path / "c33.png")
    with Image.open(tmp_path / "one.png") as im:
        assert im.size == (1, 1)
    one = np.asarray(Image.open(tmp_path / "one.png").convert("RGB"), dtype=int)
    c33 = np.asarray(Image.open(tmp_path / "c33.png").convert("RGB"), dtype=int)
    assert np.abs(one[0, 0] - c33[16, 16]).max() <= 1


# -- EXR output ------------------------------------------------------------------------
@pytest.mark.slow
def test_exr_is_float32_linear_and_matches_png(tmp_path):
    import OpenEXR

    exr_path, png_path = tmp_path / "demo.exr", tmp_path / "demo.png"
    rt(SCENES / "demo.lua", "--size", "64x64", "-o", exr_path)
    rt(SCENES / "demo.lua", "--size", "64x64", "-o", png_path)
    rgb = OpenEXR.File(str(exr_path)).channels()["RGB"].pixels
    assert rgb.dtype == np.float32 and rgb.shape == (64, 64, 3)
    assert np.isfinite(rgb).all() and rgb.min() >= 0
    png = np.asarray(Image.open(png_path).convert("RGB"), dtype=np.float32)
    # Linear, no gamma: where the PNG is not clamped, PNG = round(255 * EXR).
    inside = (png > 0) & (png < 255)
    assert inside.mean() > 0.9
    assert np.abs(png[inside] / 255.0 - rgb[inside]).max() <= 0.5 / 255.0 + 1e-6
    # Where it is clamped, the EXR keeps the value the PNG could not hold.
    assert (rgb[png == 255] >= 1.0 - 0.5 / 255.0).all()
    assert (rgb[png == 0] <= 0.5 / 255.0).all()


# -- determinism -----------------------------------------------------------------------
@pytest.mark.slow
def test_threads_do_not_change_the_image(tmp_path):
    a, b = tmp_path / "t1.png", tmp_path / "t2.png"
    for out, threads in ((a, 1), (b, 2)):
        rt(SCENES / "mirrors.lua", "--size", "96x72", "--spp", "4", "--threads", threads, "-o", out)
    # Pixels, not bytes: the files' provenance records each render's own time.
    assert np.array_equal(load_png(a), load_png(b))
