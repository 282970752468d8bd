"""BDPT's strategies one at a time (the render option bdpt={s=, t=, weighted=},
ext/integrators/bdpt.h BdptSettings::strategy_s; issue 16 item 6).

A path of k segments can be made by k + 1 strategies (s light vertices, t camera vertices,
s + t = k + 1); BDPT runs all but (1, 1). Each alone, unweighted, is an unbiased estimator
of the light that reaches the camera by paths of exactly k segments, so they converge to
the same image; BDPT weights them by MIS so that the weights of a path sum to one, and then
the weighted strategies add up to BDPT's own length-k image: with the same seed the same
samples, so bit for bit but for rounding.

BDPT's length-k image is found as the difference of two BDPT renders with the same seed,
max_depth k and k - 1: every path shorter than k is made by the same samples with the same
weight in both (max_depth only stops subpaths growing), so it cancels.

The scene has no two surfaces that touch (a floor, a ball and a back wall held apart by
gaps), so the geometry term 1 / d^2 of a connection is bounded and every unweighted
strategy has finite variance: the noise measured from two seeds is then a fair yardstick.
"""
from __future__ import annotations

import numpy as np
import pytest
from bdpt_helpers import image

from raytracer.api import load
from raytracer.errors import SceneError

SCENE = """
root = gr.node('root')
floor = gr.rectangle('floor')
floor:scale(3, 1, 3)
floor:translate(0, -1, 0)
floor:set_material(gr.material{kd = {0.7, 0.7, 0.7}})
root:add_child(floor)
back = gr.rectangle('back')
back:scale(3, 1, 1.2)
back:rotate('x', 90)
back:translate(0, 0.5, -1.6)
back:set_material(gr.material{kd = {0.2, 0.6, 0.2}})
root:add_child(back)
ball = gr.sphere('ball')
ball:scale(0.5, 0.5, 0.5)
ball:translate(0.2, -0.2, -0.4)
ball:set_material(gr.material{kd = {0.8, 0.3, 0.2}})
root:add_child(ball)
lamp = gr.rectangle('lamp')
lamp:scale(0.6, 1, 0.6)
lamp:rotate('x', 180)
lamp:translate(-0.3, 1.2, 0)
lamp:set_material(gr.material{kd = {0, 0, 0}, emission = {6, 6, 6}})
root:add_child(lamp)
gr.render(root, 'o.png', 24, 24, {0, 0.6, 4}, {0, -0.3, -4}, {0, 1, 0}, 45, {0, 0, 0}, {},
  {integrator = 'bdpt', spp = 64, max_depth = 8, background = {0, 0, 0} OPTS})
"""
LUMA = np.array([0.2126, 0.7152, 0.0722])
BLOCK = 6   # pixels a side of the blocks compared: 16 blocks of 36 pixels


def job(write, opts=""):
    return load(write("s.lua", SCENE.replace("OPTS", opts)))[0]


def strategies(k):
    """(s, t) of every strategy BDPT runs for paths of k segments."""
    return [(s, k + 1 - s) for s in range(k + 1) if k + 1 - s >= 1 and (s, k + 1 - s) != (1, 1)]


def length_k(j, k, spp, seed):
    """BDPT's own image of the paths of exactly k segments."""
    full = image(j, max_depth=k, spp=spp, seed=seed)
    return full - image(j, max_depth=k - 1, spp=spp, seed=seed) if k > 1 else full


def strategy(write, s, t, k, spp, seed, weighted=False):
    j = job(write, f", bdpt = {{s = {s}, t = {t}, weighted = {'true' if weighted else 'false'}}}")
    return image(j, max_depth=k, spp=spp, seed=seed)


def blocks(img):
    h, w = img.shape
    return img.reshape(h // BLOCK, BLOCK, w // BLOCK, BLOCK).mean(axis=(1, 3))


def mean_and_se(a, b):
    """Block means of the luminance of two seeds' renders and their standard errors: per
    pixel (a - b)^2 / 2 estimates one render's variance; pixels are independent (each
    sample's light subpath splats at most once per strategy), so a block mean's variance is
    the mean of those over the block's pixels, halved for the two renders' average."""
    la, lb = a @ LUMA, b @ LUMA
    var = blocks((la - lb) ** 2 / 2) / BLOCK ** 2
    return blocks((la + lb) / 2), np.sqrt(var / 2)


@pytest.mark.parametrize("k", [2, 3])
def test_weighted_strategies_add_up_to_bdpt(write, k):
    """With their MIS weights, the strategies of length k sum to BDPT's length-k image:
    the same samples, so equal up to float32 rounding (1e-5 of the brightest pixel, where
    the image's noise is percents)."""
    total = sum(strategy(write, s, t, k, 16, 3, weighted=True) for s, t in strategies(k))
    want = length_k(job(write), k, 16, 3)
    assert want.max() > 0.05
    assert np.abs(total - want).max() <= 1e-5 * want.max()
    # ... and each strategy adds something of its own.
    for s, t in strategies(k):
        assert strategy(write, s, t, k, 4, 3, weighted=True).max() > 0, (s, t)


@pytest.mark.slow
@pytest.mark.parametrize("k", [2, 3])
def test_each_strategy_alone_converges_to_the_same_image(write, k):
    """Every strategy of length k alone (weight 1) against BDPT's length-k image (which has
    MIS weights summing to one per path, else it would differ from all of them): the image
    mean and each 6x6 block's mean luminance within 5 combined standard errors, measured
    from two seeds each. 16 blocks and the mean, for 3 or 4 strategies: about 70 comparisons,
    each failing a correct integrator with a chance of about 1e-5 (Student's t with 35
    degrees of freedom at 5), so together well under 1e-3."""
    ref, ref_se = mean_and_se(length_k(job(write), k, 512, 1), length_k(job(write), k, 512, 2))
    assert (ref > 0).sum() >= 12   # the top row of blocks sees mostly the lamp and the night
    for s, t in strategies(k):
        m, se = mean_and_se(strategy(write, s, t, k, 512, 1), strategy(write, s, t, k, 512, 2))
        tol = 5 * np.sqrt(se ** 2 + ref_se ** 2)
        assert np.all(np.abs(m - ref) <= tol), ((s, t), np.abs(m - ref) / tol)
        mean_tol = 5 * np.sqrt((se ** 2).sum() + (ref_se ** 2).sum()) / m.size
        assert abs(m.mean() - ref.mean()) <= mean_tol, ((s, t), m.mean(), ref.mean(), mean_tol)
        assert se.mean() < 0.1 * ref.mean(), (s, t)   # a comparison with teeth: the noise is small


def test_the_strategy_must_be_one_bdpt_runs(write):
    with pytest.raises(SceneError, match=r"options.bdpt: s and t together expected, got only s"):
        image(job(write, ", bdpt = {s = 2}"))
    with pytest.raises(SceneError, match=r"options.bdpt: a strategy BDPT runs expected .*got s = 1, t = 1"):
        image(job(write, ", bdpt = {s = 1, t = 1}"))
    with pytest.raises(SceneError, match=r"options.bdpt.t: number >= 1 expected, got 0"):
        job(write, ", bdpt = {s = 2, t = 0}")
