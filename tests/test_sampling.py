"""The sampler (raytracer/sampling/, ext/sampling/): the numpy and C++ definitions agree bit
for bit, Sobol points form (0, m, 2)-nets, stratified samples fill each stratum once, and
the image is the same whatever the batch split, pass split or thread count. Noise falls as
1/sqrt(spp) or faster."""
from __future__ import annotations

import numpy as np
import pytest

from raytracer import driver as render_module
from raytracer.driver import RenderSettings, pass_sizes, render_job
from raytracer.sampling import sequences as sq
from raytracer.sampling.samplers import CameraSampler, camera_samples_reference, strata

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
RNG = np.random.default_rng(2024)
PIXELS = RNG.integers(0, 2**32, 2000, dtype=np.uint32)
INDICES = RNG.integers(0, 1 << 20, 2000, dtype=np.uint32)


@pytest.mark.parametrize("spp, expected", [(1, (1, 1)), (4, (2, 2)), (16, (4, 4)), (6, (2, 3)),
                                            (12, (3, 4)), (7, (1, 7)), (64, (8, 8))])
def test_strata_factor_spp_as_squarely_as_possible(spp, expected):
    assert strata(spp) == expected


@pytest.mark.parametrize("kind", [sq.STRATIFIED, sq.SOBOL])
def test_python_and_cpp_sample_values_agree_bit_for_bit(core, kind):
    for dim in range(12):
        cpp = core.testing.sample_values(kind, 987654321, PIXELS, INDICES, dim)
        py = sq.sample_value(kind, 987654321, PIXELS, INDICES, dim)
        assert np.array_equal(cpp, py), f"dimension {dim}"
        assert cpp.min() >= 0 and cpp.max() < 1


@pytest.mark.parametrize("dim", [40, 511, 512, 700])
def test_hashed_values_agree_past_the_tabulated_dimension_keys(core, dim):
    # The core tabulates each dimension's key for dimensions below 512 (sampler.h DimKeys)
    # and hashes it on the fly above: both must give the definition's values.
    cpp = core.testing.sample_values(sq.STRATIFIED, 987654321, PIXELS, INDICES, dim)
    assert np.array_equal(cpp, sq.sample_value(sq.STRATIFIED, 987654321, PIXELS, INDICES, dim))


@pytest.mark.parametrize("group", [0, 2, 3, 9])
def test_the_path_tracers_block_of_sobol_values_is_sobol_value(core, group):
    # The path tracer draws its first vertex's values (groups 2 and 3) for a chunk at once;
    # 2000 samples end in a part-filled block of 64.
    block = core.testing.sobol_block_values(987654321, PIXELS, INDICES, group)
    assert block.shape == (4, len(PIXELS))
    for d in range(4):
        want = core.testing.sample_values(sq.SOBOL, 987654321, PIXELS, INDICES, 4 * group + d)
        assert np.array_equal(block[d], want), f"dimension {4 * group + d}"


@pytest.mark.parametrize("kind", [sq.STRATIFIED, sq.SOBOL])
@pytest.mark.parametrize("spp", [1, 4, 6, 7, 64])
def test_python_and_cpp_camera_samples_agree(core, kind, spp):
    pixels = np.array([0, 1, 399, 400, 5555, 119999], np.uint32)
    film, ids = core.testing.camera_samples(kind, 77, 400, spp, pixels, 2, spp + 3)
    want_film, want_ids = camera_samples_reference(kind, 77, 400, spp, pixels, 2, spp + 3)
    assert np.array_equal(film, want_film)
    assert np.array_equal(ids, want_ids)


def test_the_sobol_matrices_are_the_published_ones():
    # Joe and Kuo d = 2 is the Pascal matrix mod 2: column k has bit (31 - j) set iff C(k, j) is odd.
    from math import comb
    want = [sum(1 << (31 - j) for j in range(k + 1) if comb(k, j) % 2) for k in range(32)]
    assert [int(v) for v in sq.SOBOL_MATRICES[1]] == want
    # Dimensions 2 and 3 are new-joe-kuo-6.21201's d = 3 (s=2, a=1, m=1,3) and d = 4 (s=3,
    # a=1, m=1,3,1). The point of index 2^k is the direction number m_(k+1) / 2^(k+1); by
    # hand from the recurrences: d=3 m = 1, 3, 3, 9; d=4 m = 1, 3, 1, 5.
    top = lambda d, i: int(sq.sobol(np.array([i], np.uint32), d)[0]) / 2**32
    assert [top(2, i) for i in (1, 2, 4, 8)] == [1 / 2, 3 / 4, 3 / 8, 9 / 16]
    assert [top(3, i) for i in (1, 2, 4, 8)] == [1 / 2, 3 / 4, 1 / 8, 5 / 16]
    # Other indices XOR the columns of their set bits: 3 = 1 + 2.
    assert top(2, 3) == 0.25 and top(3, 3) == 0.25


def _is_net(x: np.ndarray, y: np.ndarray, m: int) -> bool:
    """Every elementary interval [a 2^-k, (a+1) 2^-k) x [b 2^-(m-k), ...) holds one point."""
    for k in range(m + 1):
        cells = np.floor(x * 2**k).astype(np.int64) * 2 ** (m - k) + np.floor(y * 2 ** (m - k)).astype(np.int64)
        if len(np.unique(cells)) != 2**m:
            return False
    return True


def test_scrambled_sobol_prefixes_are_nets_in_every_pixel():
    # Owen scrambling keeps the net properties of Sobol points for every prefix of 2^m
    # samples: film x, y (dimensions 0, 1) are a (0, m, 2)-net, so a pixel's first 16
    # samples are as well spread as 16 can be, and each dimension alone has one point in
    # each interval of length 2^-m.
    for pixel in (0, 12345, 2**31 + 7):
        for m in (2, 4, 6):
            s = np.arange(2**m, dtype=np.uint32)
            u = [sq.sobol_value(5, pixel, s, d).astype(np.float64) for d in range(8)]
            assert _is_net(u[0], u[1], m), (pixel, m)
            for d in range(8):
                assert len(np.unique(np.floor(u[d] * 2**m))) == 2**m, (pixel, m, d)
    # An independent uniform pair is not (the test can fail).
    u = np.random.default_rng(1).random((64, 2))
    assert not _is_net(u[:, 0], u[:, 1], 6)


def test_scrambling_differs_from_pixel_to_pixel_and_group_to_group():
    s = np.arange(16, dtype=np.uint32)
    a, b = sq.sobol_value(0, 10, s, 0), sq.sobol_value(0, 11, s, 0)
    assert not np.array_equal(np.sort(a), np.sort(b))
    # Dimension 4 (time, next group) is not a copy of dimension 0 of the same pixel.
    assert not np.allclose(sq.sobol_value(0, 10, s, 4), a)


def test_sample_values_look_uniform():
    # 20 bins of 100,000 values: counts within 5 standard deviations of 5000.
    n = 100_000
    pixels = np.arange(n, dtype=np.uint32) // 16
    samples = np.arange(n, dtype=np.uint32) % 16
    for kind in (sq.STRATIFIED, sq.SOBOL):
        for dim in (0, 2, 4, 7):
            counts = np.bincount((sq.sample_value(kind, 3, pixels, samples, dim) * 20).astype(int), minlength=20)
            assert np.abs(counts - n / 20).max() < 5 * np.sqrt(n / 20), (kind, dim)


def test_one_sample_is_the_pixel_centre():
    for name in ("sobol", "stratified"):
        film, _ = CameraSampler(5, 1, seed=3, sampler=name).samples(np.arange(10, 20, dtype=np.uint32), 0, 1)
        want = np.array([[x + 0.5, y + 0.5] for y in (2, 3) for x in range(5)], dtype=np.float32)
        assert np.array_equal(film[:, :2], want)


@pytest.mark.parametrize("spp", [4, 6, 9])
def test_stratified_samples_fill_each_stratum_once(spp):
    width = 7
    film, _ = CameraSampler(width, spp, seed=11, sampler="stratified").samples(
        np.arange(3 * width, dtype=np.uint32), 0, spp)
    xy = film[:, :2].reshape(3, width, spp, 2)
    nx, ny = strata(spp)
    for y in range(3):
        for x in range(width):
            frac = xy[y, x] - np.array([x, y])
            assert (frac >= 0).all() and (frac < 1).all()
            cells = sorted((int(fx * nx), int(fy * ny)) for fx, fy in frac)
            assert cells == sorted((i, j) for i in range(nx) for j in range(ny))


def test_permutation_is_a_permutation():
    for n in (1, 2, 3, 7, 16, 100, 1000):
        for p in (0, 1, 0xDEADBEEF):
            assert sorted(sq.permute(np.arange(n), n, p).tolist()) == list(range(n))


def test_samples_do_not_depend_on_the_batch_or_pass_split():
    s = CameraSampler(13, 8, seed=5)
    pixels = np.arange(130, dtype=np.uint32)
    whole = s.samples(pixels, 0, 8)[0]
    by_pixels = np.concatenate([s.samples(pixels[:40], 0, 8)[0], s.samples(pixels[40:], 0, 8)[0]])
    assert np.array_equal(whole, by_pixels)
    # Samples 0..2 and 3..7 of each pixel are samples 0..7.
    a = s.samples(pixels, 0, 3)[0].reshape(130, 3, 5)
    b = s.samples(pixels, 3, 5)[0].reshape(130, 5, 5)
    assert np.array_equal(whole.reshape(130, 8, 5), np.concatenate([a, b], axis=1))


def test_seed_changes_the_samples():
    pixels = np.arange(16, dtype=np.uint32)
    a = CameraSampler(8, 4, seed=1).samples(pixels, 0, 4)[0]
    b = CameraSampler(8, 4, seed=2).samples(pixels, 0, 4)[0]
    assert not np.array_equal(a, b)
    # Seeds past 32 bits are folded, not truncated.
    assert sq.fold_seed(1) != sq.fold_seed(1 + 2**32)


def test_shutter_maps_time_onto_the_interval():
    film, _ = CameraSampler(4, 64, seed=0, shutter=(0.25, 0.75)).samples(np.arange(16, dtype=np.uint32), 0, 64)
    t = film[:, 4]
    assert t.min() >= 0.25 and t.max() <= 0.75 and abs(t.mean() - 0.5) < 0.01
    still, _ = CameraSampler(4, 4, seed=0).samples(np.arange(16, dtype=np.uint32), 0, 4)
    assert (still[:, 4] == 0).all()


def test_pass_sizes_double_and_add_up():
    assert pass_sizes(1) == [1]
    assert pass_sizes(64) == [1, 1, 2, 4, 8, 16, 32]
    assert pass_sizes(300) == [1, 1, 2, 4, 8, 16, 32, 64, 64, 64, 44]
    assert pass_sizes(64, 16) == [16, 16, 32]


@pytest.mark.parametrize("sampler, filt", [("sobol", None), ("stratified", None), ("sobol", "mitchell")])
def test_image_is_the_same_for_any_batch_size_and_thread_count(write, load, monkeypatch, sampler, filt):
    from raytracer.sampling.filters import parse_filter
    job = load(write("scene.lua", SCENE))[0]
    spec = parse_filter(filt) if filt else None
    settings = lambda t: RenderSettings(spp=4, threads=t, sampler=sampler, filter=spec, aovs=True)
    reference = render_job(job, settings(1))
    monkeypatch.setattr(render_module, "BATCH_SAMPLES", 37 * 4 * 3 + 5)  # batches end mid-row
    for threads in (1, 2, 3):
        r = render_job(job, settings(threads))   # the film's bands of rows differ with the threads
        assert np.array_equal(r.image, reference.image), f"threads={threads} with small batches differs"
        for name, layer in reference.layers.items():
            assert np.array_equal(r.layers[name], layer), f"{name} at threads={threads} differs"


@pytest.mark.parametrize("sampler", ["stratified", "sobol"])
def test_noise_falls_at_least_as_one_over_sqrt_spp(write, load, sampler):
    # RMSE against a 1024-spp render halves (or better) each time spp is multiplied by 4.
    job = load(write("scene.lua", SCENE))[0]
    ref = render_job(job, RenderSettings(spp=1024, seed=99, sampler=sampler)).image
    err = {}
    for spp in (4, 16, 64):
        img = render_job(job, RenderSettings(spp=spp, seed=1, sampler=sampler)).image
        err[spp] = np.sqrt(np.mean((img - ref) ** 2))
    assert err[4] / err[16] > 1.7 and err[16] / err[64] > 1.7, err


def test_dimensions_the_camera_does_not_use_are_left_out_not_changed(core):
    pixels = np.arange(50, dtype=np.uint32)
    full, _ = core.testing.camera_samples(1, 9, 10, 8, pixels, 0, 8, dims=5)
    for dims in (2, 4):
        part, _ = core.testing.camera_samples(1, 9, 10, 8, pixels, 0, 8, dims=dims)
        assert np.array_equal(part[:, :dims], full[:, :dims])
        assert (part[:, dims:4] == 0.5).all() and (part[:, 4] == 0).all()


@pytest.mark.parametrize("per_pixel", [1, 2, 3, 63, 64, 65, 130])
def test_camera_samples_agree_for_any_pass_size(core, per_pixel):
    # The core computes Sobol samples in blocks of 64 across pixels: every block edge.
    pixels = np.array([0, 7, 1234, 99999, 5, 6], np.uint32)
    for dims in (2, 4, 5):
        film, ids = core.testing.camera_samples(1, 5, 400, 256, pixels, 3, per_pixel, dims=dims)
        want, want_ids = camera_samples_reference(1, 5, 400, 256, pixels, 3, per_pixel)
        assert np.array_equal(film[:, :dims], want[:, :dims]) and np.array_equal(ids, want_ids)
