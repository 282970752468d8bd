"""Film sampling and reconstruction (raytracer/sampling/): stratification, determinism
whatever the batch split or thread count, and the box filter against numpy's mean."""
from __future__ import annotations

import numpy as np
import pytest

from raytracer import render as render_module
from raytracer.render import RenderSettings, render_job
from raytracer.sampling.film import box_filter
from raytracer.sampling.samplers import FilmSampler, strata

SCENE = """\
root = gr.node('root')
m = gr.material({0.7, 0.3, 0.2}, {0.5, 0.5, 0.5}, 20, 0.3)
for i = 0, 4 do
  local s = gr.nh_sphere('s' .. i, {i * 2.2 - 4.4, 0, 0}, 1)
  s:set_material(m)
  root:add_child(s)
end
floor = gr.nh_box('floor', {-10, -2, -10}, 20)
floor:scale(1, 0.05, 1)
floor:translate(0, -0.9, 0)
root:add_child(floor)
gr.render(root, 'x.png', 37, 23, {0, 2, 12}, {0, -2, -12}, {0, 1, 0}, 40, {0.1, 0.1, 0.1},
          {gr.light({5, 10, 8}, {0.9, 0.9, 0.9}, {1, 0, 0})})
"""


@pytest.mark.parametrize("spp, expected", [(1, (1, 1)), (4, (2, 2)), (16, (4, 4)), (6, (2, 3)),
                                            (12, (3, 4)), (7, (1, 7)), (64, (8, 8))])
def test_strata_factor_spp_as_squarely_as_possible(spp, expected):
    assert strata(spp) == expected


def test_one_sample_is_the_pixel_centre():
    xy = FilmSampler(5, 1, seed=3).samples(2, 4)
    want = np.array([[x + 0.5, y + 0.5] for y in (2, 3) for x in range(5)], dtype=np.float32)
    assert np.array_equal(xy, want)


@pytest.mark.parametrize("spp", [4, 6, 9])
def test_jittered_samples_fill_each_stratum_once(spp):
    width = 7
    xy = FilmSampler(width, spp, seed=11).samples(0, 3).reshape(3, width, spp, 2)
    nx, ny = strata(spp)
    for y in range(3):
        for x in range(width):
            frac = xy[y, x] - np.array([x, y])
            assert (frac >= 0).all() and (frac < 1).all()
            cells = sorted((int(fx * nx), int(fy * ny)) for fx, fy in frac)
            assert cells == sorted((i, j) for i in range(nx) for j in range(ny))


def test_samples_do_not_depend_on_the_batch_split():
    s = FilmSampler(13, 8, seed=5)
    whole = s.samples(0, 10)
    parts = np.concatenate([s.samples(0, 3), s.samples(3, 4), s.samples(4, 10)])
    assert np.array_equal(whole, parts)


def test_seed_changes_the_jitter():
    a = FilmSampler(8, 4, seed=1).samples(0, 2)
    b = FilmSampler(8, 4, seed=2).samples(0, 2)
    assert not np.array_equal(a, b)


def test_box_filter_is_the_mean_of_each_pixels_samples():
    rng = np.random.default_rng(0)
    width, rows, spp = 6, 4, 5
    r = rng.random((rows * width * spp, 3), dtype=np.float32)
    want = r.reshape(rows, width, spp, 3).mean(axis=2)
    assert np.allclose(box_filter(r, width, spp), want, rtol=1e-6, atol=1e-7)
    assert np.array_equal(box_filter(r[: rows * width], width, 1), r[: rows * width].reshape(rows, width, 3))


def test_image_is_the_same_for_any_batch_size_and_thread_count(write, load, monkeypatch):
    job = load(write("scene.lua", SCENE))[0]
    reference = render_job(job, RenderSettings(spp=4, threads=1)).image
    monkeypatch.setattr(render_module, "BATCH_SAMPLES", 37 * 4 * 3)  # 3 rows a batch
    for threads in (1, 2, 3):
        img = render_job(job, RenderSettings(spp=4, threads=threads)).image
        assert np.array_equal(img, reference), f"threads={threads} with small batches differs"


def test_supersampled_image_converges_to_the_pixel_average(write, load):
    # Noise falls with more samples: 64 spp is closer to 256 spp than 4 spp is.
    job = load(write("scene.lua", SCENE))[0]
    ref = render_job(job, RenderSettings(spp=256)).image
    err4 = np.sqrt(np.mean((render_job(job, RenderSettings(spp=4, seed=1)).image - ref) ** 2))
    err64 = np.sqrt(np.mean((render_job(job, RenderSettings(spp=64, seed=1)).image - ref) ** 2))
    assert err64 < 0.5 * err4
