"""Colour of image textures (gr-api.md section 3): an 8-bit texture reproduces its pixel
values under its integrator's default output. A grey-128 texel on kd {1,1,1} comes out as
128 in the PNG under 'whitted' (ambient 1, the classic linear clamp: the texel is taken as
stored) and under 'path' (a uniform white background lights the wall, and the sRGB curve
encodes back what was decoded). `colorspace` overrides: 'srgb' always decodes, 'linear'
never does, 'auto' (the default) decodes exactly when the output curve is not 'clamp'.

The expected values are the sRGB transfer function's, not rt's: 128/255 = 0.50196 stored,
0.21586 decoded (IEC 61966-2-1)."""
from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
from PIL import Image

import raytracer
from raytracer.errors import SceneError

STORED = 128 / 255
DECODED = ((128 / 255 + 0.055) / 1.055) ** 2.4

SCENE = """
local m = gr.material({{1, 1, 1}}, {{0, 0, 0}}, 10)
local b = gr.nh_box('wall', {{-10, -10, -20}}, 20)
b:set_material(m)
b:set_texture({texture})
local root = gr.node('root')
root:add_child(b)
gr.render(root, 'out.png', 16, 16, {{0, 0, 5}}, {{0, 0, -1}}, {{0, 1, 0}}, 30, {{1, 1, 1}}, {{}},
          {{integrator = '{integrator}', background = {{1, 1, 1}}, spp = 4}})
"""


@pytest.fixture
def scene(tmp_path):
    Image.fromarray(np.full((4, 4, 3), 128, np.uint8)).save(tmp_path / "grey.png")

    def make(integrator="whitted", texture="gr.texture('grey.png')"):
        path = tmp_path / f"s_{integrator}.lua"
        path.write_text(SCENE.format(integrator=integrator, texture=texture))
        return path
    return make


def linear(path, **overrides) -> float:
    """The render's mean linear value (the wall fills the image)."""
    return float(raytracer.render(path, **overrides).mean())


@pytest.mark.slow
@pytest.mark.parametrize("integrator", ["whitted", "path"])
def test_a_grey_128_texel_comes_out_as_128_in_the_png(scene, tmp_path, integrator):
    png = tmp_path / f"{integrator}.png"
    raytracer.render(scene(integrator), output=png)
    values = np.asarray(Image.open(png).convert("RGB"), np.float64)
    if integrator == "whitted":
        assert np.abs(values - 128).max() <= 1, values.mean()
    else:   # the path tracer's 4 samples a pixel are noisy pixel by pixel, not on average
        assert abs(values.mean() - 128) <= 1, values.mean()


@pytest.mark.parametrize("integrator,tonemap,expected", [
    ("whitted", "clamp", STORED), ("whitted", "srgb", DECODED), ("whitted", "filmic", DECODED),
    ("path", "clamp", STORED), ("path", "srgb", DECODED), ("path", "filmic", DECODED)])
def test_auto_follows_the_output_curve(scene, integrator, tonemap, expected):
    assert linear(scene(integrator), tonemap=tonemap) == pytest.approx(expected, rel=2e-3)


@pytest.mark.parametrize("colorspace,expected", [("srgb", DECODED), ("linear", STORED)])
@pytest.mark.parametrize("tonemap", ["clamp", "srgb"])
def test_an_explicit_colorspace_ignores_the_output(scene, colorspace, expected, tonemap):
    path = scene("whitted", f"gr.texture('grey.png', {{colorspace = '{colorspace}'}})")
    assert linear(path, tonemap=tonemap) == pytest.approx(expected, rel=2e-3)


def test_a_file_name_given_to_set_texture_is_auto(scene):
    path = scene("whitted", "'grey.png'")
    assert linear(path) == pytest.approx(STORED, rel=2e-3)
    assert linear(path, tonemap="srgb") == pytest.approx(DECODED, rel=2e-3)


def test_the_flag_changes_what_auto_decodes(scene, tmp_path):
    """rt --tonemap srgb on a classic scene: the texture is decoded, so the PNG still shows 128."""
    out = tmp_path / "flag.png"
    subprocess.run([sys.executable, "-m", "raytracer", str(scene("whitted")), "-o", str(out), "--tonemap", "srgb",
                    "--quiet"], check=True)
    values = np.asarray(Image.open(out).convert("RGB"), np.float64)
    assert np.abs(values - 128).max() <= 1


def test_a_wrong_colorspace_is_one_line_naming_the_choices(scene):
    path = scene("whitted", "gr.texture('grey.png', {colorspace = 'sRGB'})")
    with pytest.raises(SceneError) as e:
        raytracer.load(path)
    msg = str(e.value)
    assert "options.colorspace: 'auto', 'srgb' or 'linear' expected, got 'sRGB'" in msg
    assert "did you mean 'srgb'" in msg and "\n" not in msg


def test_a_normal_map_has_no_colorspace(scene):
    path = scene("whitted", "gr.normal_map('grey.png', {colorspace = 'srgb'})")
    with pytest.raises(SceneError, match="colorspace"):
        raytracer.load(path)
