"""Adaptive sampling: --spp is the most a pixel takes, --min-spp the least, and a pixel
stops once the standard error of its brightness falls below noise_threshold times that
brightness. The decision uses only the pixel's own earlier samples, so the image stays
the same at any thread count, batch size or row band."""
from __future__ import annotations

import numpy as np
import pytest

from raytracer import driver as render_module
from raytracer.driver import RenderSettings, render_job

# Left: a flat grey wall (every sample the same); right: a wall of small mirrored spheres
# in front of the gradient (edges and reflections: noisy pixels).
SCENE = """\
grey = gr.material({0.5, 0.5, 0.5}, {0, 0, 0}, 1)
shiny = gr.material({0.3, 0.2, 0.1}, {0.6, 0.6, 0.6}, 40, 0.6)
root = gr.node('root')
wall = gr.nh_box('wall', {-4, -2, -6}, 4)
wall:set_material(grey)
root:add_child(wall)
for i = 0, 5 do
  for j = 0, 5 do
    local s = gr.nh_sphere('s' .. i .. j, {0.35 + i * 0.33, -0.9 + j * 0.36, -3}, 0.12)
    s:set_material(shiny)
    root:add_child(s)
  end
end
gr.render(root, 'a.png', 40, 24, {0, 0, 2}, {0, 0, -1}, {0, 1, 0}, 40, {0.4, 0.4, 0.4},
          {gr.light({2, 3, 4}, {0.8, 0.8, 0.8}, {1, 0, 0})})
"""


def settings(**kw):
    base = dict(spp=64, min_spp=8, noise_threshold=0.02)
    base.update(kw)
    return RenderSettings(**base)


def test_smooth_pixels_stop_at_min_spp_and_noisy_ones_go_on(write, load):
    job = load(write("a.lua", SCENE))[0]
    r = render_job(job, settings())
    n = r.layers["samples"]
    assert n.min() >= 8 and n.max() <= 64
    left = n[:, :8]                 # the flat wall: zero variance after 8 samples
    assert (left == 8).all()
    assert n[:, 24:].max() == 64    # sphere edges use the whole budget
    assert n.mean() < 0.7 * 64      # and overall far fewer samples than the fixed 64


def test_adaptive_image_is_close_to_the_full_one(write, load):
    job = load(write("a.lua", SCENE))[0]
    full = render_job(job, RenderSettings(spp=64)).image
    adaptive = render_job(job, settings()).image
    ref = render_job(job, RenderSettings(spp=512, seed=7)).image
    err_full = np.sqrt(np.mean((full - ref) ** 2))
    err_adaptive = np.sqrt(np.mean((adaptive - ref) ** 2))
    assert err_adaptive < 1.5 * err_full + 1e-3


def test_adaptive_is_deterministic_across_threads_batches_and_bands(write, load, monkeypatch):
    job = load(write("a.lua", SCENE))[0]
    ref = render_job(job, settings(threads=1))
    monkeypatch.setattr(render_module, "BATCH_SAMPLES", 40 * 8 * 3 + 11)
    for threads in (1, 2):
        r = render_job(job, settings(threads=threads))
        assert np.array_equal(r.image, ref.image) and np.array_equal(r.layers["samples"], ref.layers["samples"])
    band = render_job(job, settings(), rows=(5, 17))
    assert np.array_equal(band.image, ref.image[5:17])
    assert np.array_equal(band.layers["samples"], ref.layers["samples"][5:17])


def test_threshold_zero_or_min_at_spp_is_plain_sampling(write, load):
    job = load(write("a.lua", SCENE))[0]
    plain = render_job(job, RenderSettings(spp=16))
    assert np.array_equal(render_job(job, settings(spp=16, noise_threshold=0)).image, plain.image)
    assert np.array_equal(render_job(job, settings(spp=16, min_spp=16)).image, plain.image)
    assert (plain.layers["samples"] == 16).all()


@pytest.mark.slow
def test_adaptive_options_in_the_table_and_flags(write, run_rt, tmp_path):
    import OpenEXR
    scene = write("a.lua", SCENE.replace("{1, 0, 0})})", "{1, 0, 0})}, {spp = 32, min_spp = 4, noise_threshold = 0.05})"))
    r = run_rt(scene, "-q", "-o", tmp_path / "a.exr", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    with OpenEXR.File(str(tmp_path / "a.exr")) as f:
        n = f.channels()["samples"].pixels
    assert n.min() == 4 and n.max() == 32
    r = run_rt(scene, "-o", tmp_path / "c.png", cwd=tmp_path)
    assert r.returncode == 0 and "32 spp at most, " in r.stdout and " on average" in r.stdout, r.stdout
    r = run_rt(scene, "-q", "-o", tmp_path / "b.exr", "--min-spp", "2", "--spp", "8", cwd=tmp_path)
    with OpenEXR.File(str(tmp_path / "b.exr")) as f:
        n = f.channels()["samples"].pixels
    assert n.min() == 2 and n.max() == 8
    bad = write("bad.lua", SCENE.replace("{1, 0, 0})})", "{1, 0, 0})}, {noise_treshold = 0.1})"))
    r = run_rt(bad, "-q", cwd=tmp_path)
    assert r.returncode == 2 and "did you mean 'noise_threshold'" in r.stderr
