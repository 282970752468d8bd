"""Denoising (render option `denoise`, `--denoise`; raytracer/denoise.py): the option from
Lua, the command line, a manifest and the API; a denoised image is closer to a converged one
than the noisy one; the EXR keeps the noisy image; the same bits at any thread count; one
line when the denoiser cannot be loaded."""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import OpenEXR
import pytest

from raytracer import cli, denoise
from raytracer.batch.manifest import load_manifest
from raytracer.driver import RenderSettings, render_job, resolve
from raytracer.errors import RtError, SceneError
from raytracer.imageio.metadata import read_metadata, typed

ROOT = Path(__file__).resolve().parents[1]
CORNELL = ROOT / "scenes" / "cornell.lua"   # path traced, Gaussian-filtered: noisy at a few spp
SCENE = ('root = gr.node("root")\ns = gr.nh_sphere("s", {0, 0, -5}, 1)\nroot:add_child(s)\n'
         'gr.render(root, "o.png", 12, 8, {0, 0, 0}, {0, 0, -1}, {0, 1, 0}, 40, {0.3, 0.3, 0.3}, {}, OPTS)\n')


def test_the_option_from_lua_the_flag_and_a_manifest(write, load):
    assert load(write("on.lua", SCENE.replace("OPTS", "{denoise = true}")))[0].options["denoise"] is True
    job = load(write("off.lua", SCENE.replace("OPTS", "{}")))[0]
    assert resolve(job, RenderSettings()).denoise is False
    assert resolve(job, RenderSettings(denoise=True)).denoise is True
    p = cli.parser()
    assert p.parse_args(["s.lua", "--denoise"]).denoise is True
    assert p.parse_args(["s.lua", "--no-denoise"]).denoise is False
    assert p.parse_args(["s.lua"]).denoise is None   # the script's own
    write("s.lua", SCENE.replace("OPTS", "{}"))
    m = load_manifest(write("jobs.toml", '[[job]]\nscene = "s.lua"\ndenoise = true\n'
                                         '[[job]]\nscene = "s.lua"\noutput = "b.png"\ndenoise = "no"\n'))
    assert [j.render["denoise"] for j in m.jobs] == [True, False]


def test_bad_values_are_refused_in_one_line(write, load):
    for given, said in (("1", "the number 1"), ("'yes'", "the string 'yes'")):
        with pytest.raises(SceneError, match=f"options.denoise: true or false expected, got {said}"):
            load(write("bad.lua", SCENE.replace("OPTS", f"{{denoise = {given}}}")))
    job = load(write("s.lua", SCENE.replace("OPTS", "{}")))[0]
    with pytest.raises(TypeError, match="denoise: True or False expected, got 'yes'"):
        resolve(job, RenderSettings(denoise="yes"))   # raytracer.render(..., denoise='yes')
    with pytest.raises(RtError, match=r"jobs.toml:3: job 1: denoise: expected true or false, got '3'"):
        load_manifest(write("jobs.toml", '[[job]]\nscene = "s.lua"\ndenoise = 3\n'))


def _cornell(load, size=32, **settings):
    job = load(CORNELL)[0]
    return render_job(job, RenderSettings(width=size, height=size, threads=2, **settings))


def _rmse(a, b):
    return float(np.sqrt(np.mean((a - b) ** 2)))


@pytest.mark.slow
def test_a_denoised_render_is_closer_to_a_converged_one(load):
    ref = _cornell(load, 48, spp=256).image
    noisy = _cornell(load, 48, spp=4)
    denoised = _cornell(load, 48, spp=4, denoise=True)
    assert not noisy.denoised and denoised.denoised
    # The noisy image is the render's own, whatever denoising does after it.
    assert np.array_equal(denoised.layers["noisy"], noisy.image)
    lamp = 9   # the rows below the lamp: its edge is a step no filter keeps
    before, after = _rmse(noisy.image[lamp:], ref[lamp:]), _rmse(denoised.image[lamp:], ref[lamp:])
    assert after < 0.7 * before, (before, after)   # measured: 0.026 -> 0.013


@pytest.mark.slow
def test_the_denoiser_reads_a_box_filtered_beauty_beside_the_gaussian_one(load):
    gaussian = _cornell(load, spp=4, denoise=True)
    box = _cornell(load, spp=4, filter="box")
    assert "noisy_box" in gaussian.layers
    np.testing.assert_allclose(gaussian.layers["noisy_box"], box.image, rtol=1e-6, atol=1e-7)
    boxed = _cornell(load, spp=4, filter="box", denoise=True)
    assert "noisy_box" not in boxed.layers   # the box image is the denoiser's input itself
    assert np.array_equal(boxed.layers["noisy"], box.image)


@pytest.mark.slow
def test_the_same_bits_at_one_and_two_threads(load):
    job = load(CORNELL)[0]
    one, two = (render_job(job, RenderSettings(width=24, height=24, spp=4, threads=t, denoise=True))
                for t in (1, 2))
    assert one.denoised and np.array_equal(one.image, two.image)


@pytest.mark.slow
def test_the_exr_keeps_the_noisy_image_and_the_guides_and_says_it_was_denoised(tmp_path):
    out = tmp_path / "c.exr"
    assert cli.main([str(CORNELL), "--size", "24x24", "--spp", "4", "--denoise", "-q", "-o", str(out)]) == 0
    channels = OpenEXR.File(str(out)).channels()
    assert {"RGB", "noisy", "noisy_box", "albedo", "normal"} <= set(channels)
    rgb, noisy = channels["RGB"].pixels, channels["noisy"].pixels
    assert rgb.shape == noisy.shape == (24, 24, 3) and not np.array_equal(rgb, noisy)
    meta = typed(read_metadata(out))
    assert meta["denoised"] is True and meta["denoiser"].startswith("Intel Open Image Denoise")
    assert meta["denoise_time"] >= 0
    png = tmp_path / "c.png"
    assert cli.main([str(CORNELL), "--size", "24x24", "--spp", "4", "-q", "-o", str(png)]) == 0
    assert "denoised" not in typed(read_metadata(png))


def test_previews_are_denoised_too(write, load):
    job = load(write("s.lua", SCENE.replace("OPTS", "{spp = 4, denoise = true}")))[0]
    seen = []
    result = render_job(job, RenderSettings(preview_every=0.0), preview=lambda r: seen.append(r.denoised))
    assert seen and all(seen) and result.denoised


def test_a_missing_denoiser_is_one_line_before_rendering(write, monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "pyoidn", None)   # import pyoidn fails
    monkeypatch.setattr(denoise, "_filters", {})
    scene = write("s.lua", SCENE.replace("OPTS", "{}"))
    out = scene.parent / "o.png"
    assert cli.main([str(scene), "--denoise", "-o", str(out)]) == cli.EXIT_BAD_INPUT
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("rt: denoise: Intel Open Image Denoise is not available"), err
    assert "pip install pyoidn" in err[0] and not out.exists()

