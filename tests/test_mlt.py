"""Metropolis light transport (integrator='mlt', ext/integrators/mlt*.{h,cpp}).

What the chains must keep: each chain keeps one path depth, and each step splats the
current state and the proposal with weights (1 - a) / f and a / f of their luminance f
times their depth's weight, and the image is scaled so that its mean luminance is b: the
mean luminance of the bootstrap's 10^5 BDPT samples, combined with the depths' mean
targets as the large steps add to them. What the mutations decide is how the brightness is
spread over the pixels, which the furnace (flat) and the regions of the room (against
BDPT) check, and what the paths of one depth and one strategy carry, which their means
depth by depth (against BDPT's light of that many segments) check.
"""
from __future__ import annotations

import numpy as np
import pytest
from bdpt_helpers import render
from bdpt_helpers import room as bdpt_room

from raytracer import _core
from raytracer.api import load
from raytracer.driver import RenderSettings, render_job

LUMA = np.array([0.2126, 0.7152, 0.0722])

# The small diffuse room (bdpt_helpers.ROOM, test_bdpt.py's) with its ball near the left
# wall; INTEGRATOR, SPP and OPTS are filled in by room().
ROOM = bdpt_room("0.35", "-0.3, -0.65, -0.2", max_depth=6, options="OPTS")


def room(integrator: str, spp: int, opts: str = "") -> str:
    return ROOM.replace("INTEGRATOR", integrator).replace("SPP", str(spp)).replace("OPTS", opts)


FURNACE = """
root = gr.node('root')
local b = gr.sphere('b')
b:set_material(gr.material{kd = {1, 1, 1}})
root:add_child(b)
local c = gr.cube('c')
c:translate(-0.5, -0.5, -0.5)
c:scale(0.8, 0.8, 0.8)
c:rotate('y', 30)
c:translate(1.3, -0.3, 0.4)
c:set_material(gr.material{kd = {1, 1, 1}})
root:add_child(c)
gr.render(root, 'f.png', 16, 16, {0, 0, 5}, {0, 0, -1}, {0, 1, 0}, 40, {0, 0, 0}, {},
  {integrator = 'mlt', spp = 256, max_depth = 50, background = {0.5, 0.5, 0.5}})
"""


def test_white_furnace(write):
    """Surfaces of albedo 1 under a uniform sky of radiance 0.5 send back exactly 0.5
    everywhere. The image mean is b, mostly the mean of the bootstrap's 10^5 samples at
    these mutation counts (the large steps add the rest), whose luminance varies by well
    under its mean (roulette weights near 1): a relative standard error under 0.3%, so
    within 1.5% is over 5 of them. The pixels' spread around 0.5 is the chains' noise
    only: four times the mutations halve it (0.5, allowed up to 0.6; an uneven image, a
    strategy splatted at the wrong pixel, would not shrink so), and at 2048 mutations a
    pixel it is under a tenth of the value, no pixel off by more than 0.2. (Each chain
    keeps one of the 50 depths: at 1024 mutations the spread was 0.056.)"""
    img = render(write, FURNACE.replace("spp = 256", "spp = 512"))
    fine = render(write, FURNACE.replace("spp = 256", "spp = 2048"))
    for im in (img, fine):
        assert np.isfinite(im).all()
        assert abs(im.mean() - 0.5) < 0.0075, im.mean()
    assert np.std(fine - 0.5) < 0.6 * np.std(img - 0.5), (np.std(fine), np.std(img))
    assert np.std(fine) < 0.05 and np.abs(fine - 0.5).max() < 0.2, (np.std(fine), np.abs(fine - 0.5).max())


def test_same_image_at_one_and_two_threads(write):
    lua = room("mlt", 16, ", mlt = {bootstrap = 4096, chains = 300}")
    one = render(write, lua, threads=1)
    two = render(write, lua, threads=2)
    assert np.array_equal(one, two)
    assert one.max() > 0.05
    assert not np.array_equal(one, render(write, lua, threads=2, seed=5))


def test_agrees_with_bdpt(write):
    """The room's mean luminance and its regions (the red and green walls' halves, the
    floor's and the ceiling's bands) against BDPT's at 256 spp, seeds 1 and 2. MLT's mean
    is b, the mean target of n independent BDPT samples (10^5 bootstrap and 0.3 of the
    mutations large steps): its variance is a BDPT sample's over n, which BDPT's renders
    give: within pixels 256 times a pixel's variance (from the two seeds), between pixels
    the spread of their means (the lamp's pixels make it large). Within 4.5 standard errors
    of both (n = 10^5: the large steps, paths of one strategy, go into the depths' shares
    of b, not into b). The regions' shares of the image (independent of b) within 6%: 96-144 pixels
    at 1024 mutations a pixel (a chain keeps its path depth and a mutation makes one
    strategy's path: cheaper than a BDPT sample, noisier; at 256 a region's share was
    off by up to 13%)."""
    b1, b2 = (render(write, room("bdpt", 256), seed=s) @ LUMA for s in (1, 2))
    bdpt = (b1 + b2) / 2
    var_pixel = (b1 - b2) ** 2 / 2                     # one render's, per pixel
    se_bdpt = np.sqrt(var_pixel.mean() / bdpt.size / 2)
    var_f = 256 * var_pixel.mean() + bdpt.var()        # a sample's: within and between pixels
    n = 100000
    rgb = render(write, room("mlt", 1024), seed=1)
    assert np.isfinite(rgb).all()
    mlt = rgb @ LUMA
    tol = 4.5 * np.sqrt(se_bdpt ** 2 + var_f / n)
    assert abs(mlt.mean() - bdpt.mean()) <= tol, (mlt.mean(), bdpt.mean(), tol)
    regions = {"left": (slice(4, 20), slice(0, 6)), "right": (slice(4, 20), slice(18, 24)),
               "floor": (slice(20, 24), slice(0, 24)), "ceiling": (slice(0, 4), slice(0, 24))}
    for name, (ys, xs) in regions.items():
        rm, rb = mlt[ys, xs].mean() / mlt.mean(), bdpt[ys, xs].mean() / bdpt.mean()
        assert rm == pytest.approx(rb, rel=0.06), (name, rm, rb)
    assert rgb[4:20, 0:6, 0].mean() > 2 * rgb[4:20, 0:6, 1].mean()   # the red wall is red
    assert rgb[4:20, 18:24, 1].mean() > 2 * rgb[4:20, 18:24, 0].mean()


def test_spp_is_mutations_per_pixel_unless_the_table_says(write):
    from raytracer.driver import resolve
    job = load(write("s.lua", room("mlt", 8, ", mlt = {large_step = 0.5}")))[0]
    r = resolve(job, RenderSettings())
    assert r.mlt == {"large_step": 0.5} and r.spp == 8
    res = render_job(job, RenderSettings(spp=2))
    assert res.spp == 2 and res.complete
    job = load(write("s.lua", room("mlt", 8, ", mlt = {mutations_per_pixel = 3, chains = 100}")))[0]
    assert render_job(job, RenderSettings()).spp == 3


def test_the_option_is_in_the_schema():
    assert "mlt" in _core.IntegratorKind.__members__
    s = _core.render_settings
    assert s["max_depth"].defaults["mlt"] == s["max_depth"].defaults["bdpt"]
    assert s["tonemap"].defaults["mlt"] == "srgb"
    f = s["mlt"].fields
    assert set(f) == {"mutations_per_pixel", "large_step", "bootstrap", "chains", "direct"}
    assert f["large_step"].default == 0.3 and f["bootstrap"].default == 100000
    from raytracer.cli import parser
    assert parser().parse_args(["scene.lua", "--integrator", "mlt"]).integrator == "mlt"


@pytest.mark.parametrize("opts, message", [
    ("mlt = {large_step = 1.5}", "options.mlt.large_step: a probability from 0 to 1 expected, got 1.5"),
    ("mlt = {chains = 0}", "options.mlt.chains: number >= 1 expected, got 0"),
    ("mlt = {bootstrap = 2.5}", "options.mlt.bootstrap: "),
    ("mlt = {mutations_per_pixel = 0}", "options.mlt.mutations_per_pixel: number >= 1 expected, got 0"),
    ("mlt = {large_stp = 0.2}", "unknown field 'large_stp' (did you mean 'large_step'?)"),
    ("mlt = 3", "options.mlt: "),
])
def test_bad_options_are_one_line_errors(write, run_rt, tmp_path, opts, message):
    write("s.lua", room("mlt", 1, ", " + opts))
    r = run_rt("s.lua", "-q", cwd=tmp_path)
    assert r.returncode == 2, r.stderr
    line = next(i for i, t in enumerate(ROOM.splitlines(), 1) if t.startswith("gr.render"))
    assert r.stderr.startswith(f"s.lua:{line}: gr.render: ") and message in r.stderr, r.stderr
    assert r.stderr.count("\n") == 1 and "Traceback" not in r.stderr


def test_a_band_is_the_whole_image_s_rows(write):
    job = load(write("s.lua", room("mlt", 2, ", mlt = {bootstrap = 2000}")))[0]
    whole = render_job(job, RenderSettings()).image
    band = render_job(job, RenderSettings(), rows=(5, 11)).image
    assert np.array_equal(band, whole[5:11])


def test_what_mlt_does_not_do_is_said_once(write):
    job = load(write("s.lua", room("mlt", 1, ", mlt = {bootstrap = 1000}, noise_threshold = 0.1")))[0]
    with pytest.warns(UserWarning, match="does not sample adaptively") as caught:
        img = render_job(job, RenderSettings()).image
    assert len(caught) == 1 and np.isfinite(img).all()


def mlt_counts(write, monkeypatch, lua: str, **settings) -> tuple[dict, np.ndarray]:
    """What the MLT render's last core call returned (ray counts, brightness, and each
    depth's mean colour, mean squares and number of one-strategy paths), and the image."""
    got = []
    render_mlt = _core.Integrator.render_mlt

    def spy(self, film, steps):
        got.append(render_mlt(self, film, steps))
        return got[-1]

    monkeypatch.setattr(_core.Integrator, "render_mlt", spy)
    img = render(write, lua, **settings)
    return got[-1], img


def test_paths_of_one_strategy_agree_with_bdpt_depth_by_depth(write, monkeypatch):
    """Each chain keeps one path depth d (d + 1 segments) and a mutation makes one strategy's
    path of it, with exact subpath lengths and no roulette, times the number of strategies:
    the mean luminance of those paths (the bootstrap's and the large steps', depth_means) is
    an estimate, independent of BDPT's, of the light carried by paths of exactly d + 1
    segments, which is BDPT's mean at max_depth d + 1 minus its mean at max_depth d (two
    seeds each, the same seed subtracted). For 1..4 segments within 5 combined standard
    errors: MLT's from the paths' own spread (var / paths, summed over the three channels'
    luminance: a path's luminance is its target), BDPT's from the two seeds per pixel (as
    test_agrees_with_bdpt). Two segments are most of the room's light: within 3%. (direct = 0:
    the chains make the paths of one segment too.)"""
    c, _ = mlt_counts(write, monkeypatch, room("mlt", 1, ", mlt = {direct = 0}"), max_depth=4)
    means, squares, paths = (np.array(c[k]) for k in ("depth_means", "depth_squares", "depth_paths"))
    assert len(means) == 4 and np.all(paths >= 25000 / 4)   # a quarter of 10^5 evenly, the rest by the light
    bdpt = {k: [render(write, room("bdpt", 128), seed=s, max_depth=k) @ LUMA for s in (1, 2)] for k in range(1, 5)}
    zero = [np.zeros((24, 24))] * 2
    for k in range(1, 5):
        m = means[k - 1] @ LUMA
        # The luminance's variance from the channels' squares is not at hand: bound it by
        # the channels' (Cauchy-Schwarz: (sum w x)^2 <= sum w * sum w x^2 for w >= 0).
        var = (squares[k - 1] @ LUMA) * LUMA.sum() - m ** 2
        d1, d2 = (bdpt[k][j] - bdpt.get(k - 1, zero)[j] for j in (0, 1))
        db = (d1 + d2) / 2
        se = np.sqrt(var / paths[k - 1] + ((d1 - d2) ** 2 / 2).mean() / d1.size / 2)
        assert abs(m - db.mean()) <= 5 * se, (k, m, db.mean(), se)
        assert se < 0.03 * db.mean() or k != 2, (k, se, db.mean())


def test_brightness_combines_the_bootstrap_with_the_large_steps(write, monkeypatch):
    """b is the bootstrap's BDPT mean b0 and S, the sum over the depths of their one-strategy
    paths' mean targets (the bootstrap's paths and every large step's: depth_means), weighted
    by their numbers of samples: w0 = bootstrap x depths for b0 (a BDPT sample is a path of
    every depth), n = the paths for S. So b0 = (b (w0 + n) - n S) / w0 must come out the
    same from renders of one seed (one bootstrap) at different mutation counts, while b
    itself moves towards S as n grows; and the image's mean luminance is b (direct = 0: no
    separate pass adds to it)."""
    boot = 1000
    got = {}
    for spp in (4, 256):
        lua = room("mlt", spp, f", mlt = {{direct = 0, bootstrap = {boot}}}")
        c, img = mlt_counts(write, monkeypatch, lua, max_depth=4)
        s_sum = float(np.sum(np.array(c["depth_means"]) @ LUMA))
        n, w0 = float(np.sum(c["depth_paths"])), boot * len(c["depth_paths"])
        got[spp] = (c["brightness"], s_sum, n, (c["brightness"] * (w0 + n) - n * s_sum) / w0)
        assert (img @ LUMA).mean() == pytest.approx(c["brightness"], rel=1e-6)
    (_, _, n_lo, b0_lo), (b_hi, s_hi, n_hi, b0_hi) = got[4], got[256]
    assert n_hi > 10 * n_lo and n_hi > 10 * boot * 4   # the large steps outweigh the bootstrap
    assert b0_lo == pytest.approx(b0_hi, rel=1e-9)
    assert abs(b_hi - s_hi) < 0.1 * abs(b0_hi - s_hi) + 1e-12

