"""Reconstruction filters (ext/film/filter.h) and the splatting film (ext/film/film.cpp):
each filter's weights integrate to 1, splatting gives sum(w L) / sum(w) with the weights of
an independent numpy implementation, constant radiance stays constant up to the borders,
and the box filter of radius 0.5 is the classic per-pixel mean."""
from __future__ import annotations

import numpy as np
import pytest

from raytracer.sampling.filters import FILTERS, FilterSpec, parse_filter


def mitchell(x, B=1 / 3, C=1 / 3):
    x = np.abs(x)
    inner = ((12 - 9 * B - 6 * C) * x**3 + (-18 + 12 * B + 6 * C) * x**2 + (6 - 2 * B)) / 6
    outer = ((-B - 6 * C) * x**3 + (6 * B + 30 * C) * x**2 + (-12 * B - 48 * C) * x + (8 * B + 24 * C)) / 6
    return np.where(x < 1, inner, np.where(x < 2, outer, 0.0))


def profile(name: str, r: float, x: np.ndarray) -> np.ndarray:
    """Raw (unnormalised) 1-D profiles written out from their definitions."""
    a = np.abs(x)
    if name == "box":
        return (a <= r).astype(float)
    if name == "tent":
        return np.maximum(0, 1 - a / r)
    if name == "gaussian":
        s = r / 3
        return np.where(a <= r, np.exp(-a**2 / (2 * s * s)) - np.exp(-r * r / (2 * s * s)), 0)
    return mitchell(2 * x / r)


@pytest.mark.parametrize("name", sorted(FILTERS))
@pytest.mark.parametrize("radius", [None, 0.8, 2.5])
def test_each_filter_integrates_to_one(core, name, radius):
    spec = FilterSpec(name, radius or FILTERS[name])
    # Midpoint rule on a fine grid over the support, in 1-D and (separable) 2-D.
    n = 20000
    x = (np.arange(n) + 0.5) / n * 2 * spec.radius - spec.radius
    w = core.testing.filter_weight(spec.kind, spec.radius, x)
    dx = 2 * spec.radius / n
    assert abs(w.sum() * dx - 1) < 1e-4
    assert abs((w.sum() * dx) ** 2 - 1) < 2e-4
    assert (core.testing.filter_weight(spec.kind, spec.radius, np.array([spec.radius * 1.001, -spec.radius * 1.5])) == 0).all()
    # The shape is the definition's (up to the normalising constant).
    raw = profile(name, spec.radius, x)
    assert np.allclose(w / w.max(), raw / raw.max(), atol=1e-9)


def test_mitchell_has_its_negative_lobes(core):
    x = np.array([1.5, 0.0])
    w = core.testing.filter_weight(core.FilterKind.mitchell, 2.0, x)
    assert w[0] < 0 < w[1]


def splat(core, spec, xy, L, width, y0, y1):
    accum = np.zeros((y1 - y0, width, 4))
    f = np.zeros((len(xy), 5), np.float32)
    f[:, :2] = xy
    core.testing.film_add(spec.kind, spec.radius, f, np.asarray(L, np.float32), None, width, y0, y1, accum)
    return accum


@pytest.mark.parametrize("name", ["tent", "gaussian", "mitchell"])
def test_splatting_matches_an_independent_sum(core, name):
    spec = parse_filter(name)
    rng = np.random.default_rng(3)
    width, rows = 9, 7
    xy = rng.random((300, 2)) * [width, rows]
    xy = xy.astype(np.float32)
    L = rng.random((300, 3)).astype(np.float32)
    acc = splat(core, spec, xy, L, width, 0, rows)
    # Independent: every (sample, pixel) pair whose offset lies inside the support.
    want = np.zeros((rows, width, 4))
    for (x, y), l in zip(xy.astype(float), L.astype(float)):
        for py in range(rows):
            for px in range(width):
                dx, dy = px + 0.5 - x, py + 0.5 - y
                if abs(dx) <= spec.radius and abs(dy) <= spec.radius:
                    w = profile(name, spec.radius, np.array(dx)) * profile(name, spec.radius, np.array(dy))
                    want[py, px, :3] += w * l
                    want[py, px, 3] += w
    # Compare the resolved pixels (normalisation constants cancel).
    assert np.allclose(acc[..., :3] / acc[..., 3:], want[..., :3] / want[..., 3:], rtol=1e-6, atol=1e-7)


@pytest.mark.parametrize("name", sorted(FILTERS))
def test_constant_radiance_stays_constant_to_the_borders(core, name):
    spec = parse_filter(name)
    width, rows, spp = 8, 6, 16
    rng = np.random.default_rng(4)
    px = np.repeat(np.arange(width * rows), spp)
    xy = np.stack([px % width, px // width], 1) + rng.random((len(px), 2))
    acc = splat(core, spec, xy.astype(np.float32), np.full((len(px), 3), 0.7, np.float32), width, 0, rows)
    assert np.allclose(acc[..., :3] / acc[..., 3:], 0.7, rtol=1e-6)


def test_box_half_pixel_is_the_mean_of_each_pixels_samples(core):
    rng = np.random.default_rng(0)
    width, rows, spp = 6, 4, 5
    px = np.repeat(np.arange(width * rows), spp)
    xy = (np.stack([px % width, px // width], 1) + rng.random((len(px), 2))).astype(np.float32)
    L = rng.random((len(px), 3)).astype(np.float32)
    acc = splat(core, parse_filter("box"), xy, L, width, 0, rows)
    want = L.astype(float).reshape(rows, width, spp, 3).mean(axis=2)
    assert np.allclose(acc[..., :3] / acc[..., 3:], want, rtol=1e-12)
    assert (acc[..., 3] == spp).all()


def test_a_band_of_rows_gets_the_samples_of_the_whole_image(core):
    # The same samples splatted into rows 2..5 only equal those rows of the full film.
    spec = parse_filter("mitchell")
    rng = np.random.default_rng(5)
    xy = (rng.random((500, 2)) * [10, 8]).astype(np.float32)
    L = rng.random((500, 3)).astype(np.float32)
    full = splat(core, spec, xy, L, 10, 0, 8)
    band = splat(core, spec, xy, L, 10, 2, 5)
    assert np.array_equal(band, full[2:5])


@pytest.mark.parametrize("text, want", [("box", ("box", 0.5)), ("tent", ("tent", 1.0)),
                                        ("gaussian:2", ("gaussian", 2.0)), ("Mitchell:1.5", ("mitchell", 1.5))])
def test_filter_names_parse(text, want):
    f = parse_filter(text)
    assert (f.name, f.radius) == want


@pytest.mark.parametrize("text, message", [("gausian", "did you mean 'gaussian'"), ("box:0", "above 0"),
                                           ("tent:x", "got 'x'"), ("mitchell:40", "at most 31.5")])
def test_bad_filters_are_refused(text, message):
    with pytest.raises(ValueError, match=message):
        parse_filter(text)


@pytest.mark.slow
def test_cli_and_table_filter_errors(write, run_rt, tmp_path, render_nothing):
    scene = write("s.lua", render_nothing.replace("{})", "{}, {filter = 'mitchel'})"))
    r = run_rt(scene, "-q", cwd=tmp_path)
    assert r.returncode == 2 and r.stderr.count("\n") == 1
    assert "s.lua:1: gr.render: options.filter: a filter name" in r.stderr and "did you mean 'mitchell'" in r.stderr
    r = run_rt(write("ok.lua", render_nothing), "--filter", "tent:0", "-q", cwd=tmp_path)
    assert r.returncode == 2 and "--filter" in r.stderr and "above 0" in r.stderr.splitlines()[-1]
