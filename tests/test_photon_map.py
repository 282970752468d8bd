"""The photon map's kd-tree k-nearest-neighbour search (ext/integrators/photon_map.{h,cpp})
against numpy brute force.

_core.testing.photon_knn builds a PhotonMap over the points and queries it; the expected answer is
every point's squared distance computed in numpy, filtered by the radius and sorted. With
ties (duplicate points) the choice among equally distant points is free, so the comparison
is on the sorted distances plus a check that each returned index really is at the distance
reported."""
from __future__ import annotations

import numpy as np
import pytest

from raytracer import _core


def brute_force(points, queries, k, max_radius):
    d2 = ((queries[:, None, :] - points[None, :, :]) ** 2).sum(axis=-1)
    d2 = np.where(d2 <= max_radius ** 2, d2, np.inf)
    order = np.argsort(d2, axis=1, kind="stable")[:, :k]
    best = np.take_along_axis(d2, order, axis=1)
    out = np.full((len(queries), k), np.inf)
    out[:, : best.shape[1]] = best
    return d2, out


def check(points, queries, k, max_radius=np.inf):
    idx, dist2, r2 = _core.testing.photon_knn(points, queries, k, max_radius, with_r2=True)
    assert idx.shape == dist2.shape == (len(queries), k) and r2.shape == (len(queries),)
    all_d2, expected = brute_force(points, queries, k, max_radius)
    found = idx >= 0
    # the padding: -1 with inf, and only after the found ones
    assert np.array_equal(found, np.isfinite(dist2))
    assert np.all(found[:, :-1] | ~found[:, 1:])
    # the k smallest distances within the radius, nearest first
    assert np.allclose(dist2, expected, rtol=1e-12, atol=0)
    assert np.all(dist2[:, 1:] >= dist2[:, :-1])  # inf padding compares equal
    # each index is a real point at the distance reported, none twice
    rows = np.nonzero(found)[0]
    assert np.allclose(all_d2[rows, idx[found]], dist2[found], rtol=1e-12, atol=0)
    for q in range(len(queries)):
        got = idx[q][found[q]]
        assert len(np.unique(got)) == len(got)
    # r2: the k-th distance when k were found, else the whole search ball
    full = found[:, -1]
    assert np.array_equal(r2[full], dist2[full, -1])
    assert np.all(r2[~full] == max_radius ** 2)
    return idx, dist2


RNG = np.random.default_rng(11)
UNIFORM = RNG.random((3000, 3))
QUERIES = np.concatenate([RNG.random((300, 3)), RNG.uniform(-0.5, 1.5, (100, 3))])


@pytest.mark.parametrize("k", [1, 7, 50])
@pytest.mark.parametrize("radius", [np.inf, 0.2, 0.05, 0.0])
def test_uniform_cloud(k, radius):
    check(UNIFORM, QUERIES, k, radius)


def test_k_larger_than_the_map():
    pts = RNG.random((10, 3))
    idx, _ = check(pts, RNG.random((20, 3)), 25)
    assert np.all((idx >= 0).sum(axis=1) == 10)


def test_radius_cuts_before_k():
    idx, dist2 = check(UNIFORM, QUERIES[:50], 200, 0.08)
    assert np.any((idx < 0).any(axis=1))  # some queries have fewer than 200 within 0.08


def test_duplicate_points():
    base = RNG.random((40, 3))
    pts = np.repeat(base, 25, axis=0)  # every position 25 times
    RNG.shuffle(pts)
    q = np.concatenate([base[:10], RNG.random((30, 3))])
    for k in (1, 10, 30, 80):
        check(pts, q, k)
        check(pts, q, k, 0.15)
    idx, dist2 = check(pts, base[:10], 25)
    assert np.all(dist2 == 0)  # all 25 copies at the query itself


def test_all_points_identical():
    pts = np.tile([0.3, -0.2, 0.7], (500, 1))
    idx, dist2 = check(pts, np.array([[0.3, -0.2, 0.7], [1.0, 1.0, 1.0]]), 40)
    assert len(np.unique(idx[0])) == 40


def test_single_point():
    pts = np.array([[1.0, 2.0, 3.0]])
    idx, dist2 = check(pts, np.array([[1.0, 2.0, 3.0], [0.0, 0.0, 0.0], [1.5, 2.0, 3.0]]), 3)
    assert np.array_equal(idx[:, 0], [0, 0, 0])
    assert dist2[2, 0] == pytest.approx(0.25)
    check(pts, np.array([[0.0, 0.0, 0.0]]), 1, 1.0)  # out of reach: nothing


def test_flat_floor_of_photons():
    pts = np.column_stack([RNG.uniform(-5, 5, 4000), RNG.uniform(-5, 5, 4000), np.zeros(4000)])
    q = np.column_stack([RNG.uniform(-5, 5, 200), RNG.uniform(-5, 5, 200), RNG.uniform(-0.1, 0.1, 200)])
    for k, r in ((1, np.inf), (20, np.inf), (50, 0.3)):
        check(pts, q, k, r)


def test_clustered_points():
    centres = RNG.uniform(-10, 10, (8, 3))
    pts = np.concatenate([c + RNG.normal(scale=s, size=(400, 3)) for c, s in zip(centres, np.geomspace(1e-3, 1, 8))])
    q = np.concatenate([centres, pts[::97] + 1e-4, RNG.uniform(-10, 10, (50, 3))])
    check(pts, q, 16)
    check(pts, q, 16, 0.01)


def test_empty_map_returns_nothing():
    idx, dist2, r2 = _core.testing.photon_knn(np.zeros((0, 3)), RNG.random((5, 3)), 4, 1.0, with_r2=True)
    assert np.all(idx == -1) and np.all(np.isinf(dist2)) and np.all(r2 == 1.0)


def test_same_answer_on_any_thread_count():
    pts = RNG.random((5000, 3))
    q = RNG.random((2000, 3))
    a = _core.testing.photon_knn(pts, q, 12, 0.1, threads=1)
    b = _core.testing.photon_knn(pts, q, 12, 0.1, threads=2)
    assert np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1])


def test_bad_arguments_are_refused():
    with pytest.raises(ValueError, match="k must be"):
        _core.testing.photon_knn(UNIFORM, QUERIES, 0)
    with pytest.raises(ValueError, match="max_radius"):
        _core.testing.photon_knn(UNIFORM, QUERIES, 3, -1.0)
    with pytest.raises(ValueError, match="points"):
        _core.testing.photon_knn(UNIFORM[:, :2], QUERIES, 3)
