"""Participating media (gr.medium, n:set_medium, the render option medium=; media/medium.h,
the path tracer's medium vertices in ext/integrators/path.cpp).

Against closed forms: transmittance through a slab is exp(-sigma_t d) per channel (by
rendering, under 'path' and 'whitted'); an index-matched sphere of an empty medium changes
nothing; a scattering medium of albedo 1 under a uniform white sky is a furnace (every pixel
1, whatever the phase function or the channels' coefficients); the Henyey-Greenstein
sampling has the density it claims. Path-traced means are compared with a tolerance of 4.5
standard errors estimated from the render itself (pixels are independent samples).
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from raytracer import _core
from raytracer.api import load
from raytracer.driver import RenderSettings, render_job
from raytracer.errors import SceneError


def render(write, lua: str, name="s.lua", **settings) -> np.ndarray:
    job = load(write(name, lua))[0]
    return render_job(job, RenderSettings(**settings)).image.astype(np.float64)


def within_noise(img: np.ndarray, want, k: float = 4.5) -> None:
    """Each channel's image mean is `want` within k standard errors of the pixels' mean."""
    px = img.reshape(-1, 3)
    se = px.std(axis=0) / math.sqrt(len(px))
    assert np.all(np.abs(px.mean(axis=0) - np.asarray(want)) <= k * se + 1e-9), (px.mean(axis=0), want, se)


# An orthographic view straight down -z through a slab z in [-D/2, D/2] (a box much wider
# than the view) holding MEDIUM, in front of a uniform sky of radiance 1.
SLAB = """
local root = gr.node('root')
local slab = gr.cube('slab')
slab:translate(-0.5, -0.5, -0.5)
slab:scale(40, 40, {d})
slab:set_material(gr.material{{kd = {{0, 0, 0}}, transmit = 1, ior = 1}})
slab:set_medium(gr.medium{{{medium}}})
root:add_child(slab)
gr.render(root, 'slab.png', 24, 24, {{0, 0, 5}}, {{0, 0, -1}}, {{0, 1, 0}}, 30, {{0, 0, 0}}, {{}},
          {{integrator = '{integrator}', spp = {spp}, background = {{1, 1, 1}}, lens = {{type = 'ortho'}}}})
"""


@pytest.mark.parametrize("sigma", [(0.7, 0.7, 0.7), (0.3, 1.0, 2.5)], ids=["grey", "coloured"])
def test_transmittance_through_an_absorbing_slab_is_beer_lambert(write, sigma):
    d = 1.3
    want = np.exp(-np.array(sigma) * d)
    medium = "sigma_a = {{{:g}, {:g}, {:g}}}".format(*sigma)
    img = render(write, SLAB.format(d=d, medium=medium, integrator="path", spp=64))
    within_noise(img, want)
    assert np.allclose(img.reshape(-1, 3).mean(axis=0), want, rtol=0.03)
    # Whitted absorbs along every ray: exactly Beer-Lambert, no noise.
    whitted = render(write, SLAB.format(d=d, medium=medium, integrator="whitted", spp=1), name="w.lua")
    assert np.allclose(whitted, want, rtol=5e-4)   # the rays' surface offsets skip ~1e-4 of d


def test_scattering_counts_in_the_extinction(write):
    # Seen straight through, a scattering slab under a black sky removes light as
    # exp(-sigma_t d): a sky of 1 only behind the slab's view shows that, here under the
    # path tracer with max_depth 1 (no scattered light comes back into the view).
    d, ss, sa = 0.8, 1.1, 0.4
    img = render(write, SLAB.format(d=d, medium=f"sigma_a = {sa}, sigma_s = {ss}", integrator="path", spp=64),
                 max_depth=1)
    within_noise(img, [math.exp(-(ss + sa) * d)] * 3)


FURNACE = """
local root = gr.node('root')
local ball = gr.sphere('ball')
ball:scale(1.5, 1.5, 1.5)
ball:set_material(gr.material{{kd = {{0, 0, 0}}, transmit = 1, ior = 1}})
ball:set_medium(gr.medium{{sigma_s = {{{s}}}, g = {g}}})
root:add_child(ball)
gr.render(root, 'f.png', 16, 16, {{0, 0, 4}}, {{0, 0, -1}}, {{0, 1, 0}}, 40, {{0, 0, 0}}, {{}},
          {{integrator = 'path', spp = 64, max_depth = 1000, background = {{1, 1, 1}}}})
"""


@pytest.mark.parametrize("s, g", [("2, 2, 2", 0.0), ("2, 2, 2", 0.7), ("0.3, 1.2, 3", -0.4)],
                         ids=["isotropic", "forward", "coloured-backward"])
def test_a_white_medium_under_a_white_sky_is_a_furnace(write, s, g):
    # Albedo 1: no light is lost, so every path ends on the sky with weight 1 on average,
    # however often it scattered, for any phase function and any spectral coefficients
    # (the channel sampling's balance heuristic keeps the coloured one unbiased). Optical
    # radii of 0.5 to 4.5: deeper, Russian roulette's 5% a vertex makes the noise heavy.
    img = render(write, FURNACE.format(s=s, g=g))
    within_noise(img, [1, 1, 1])
    assert np.allclose(img.reshape(-1, 3).mean(axis=0), 1, atol=0.05)


# A lit floor and a sphere between it and the light; the sphere's medium or material vary.
SHADOW = """
local root = gr.node('root')
local floor = gr.rectangle('floor')
floor:scale(4, 1, 4)
floor:set_material(gr.material{{kd = {{0.8, 0.8, 0.8}}}})
root:add_child(floor)
local ball = gr.sphere('ball')
ball:scale(0.6, 0.6, 0.6)
ball:translate(0, 1, 0)
{ball}
root:add_child(ball)
gr.render(root, 's.png', 24, 24, {{0, 3, 3}}, {{0, -3, -3}}, {{0, 1, 0}}, 50, {{0, 0, 0}},
          {{gr.light({{0, 3, 0}}, {{10, 10, 10}}, {{1, 0, 0}})}},
          {{integrator = 'path', spp = {spp}, background = {{0, 0, 0}}{opts}}})
"""
INVISIBLE = "ball:set_material(gr.material{transmit = 1, ior = 1}); ball:set_medium(gr.medium{density = 0})"


def test_an_index_matched_boundary_of_an_empty_medium_is_invisible(write):
    # Camera rays pass it unbent and shadow rays through it: the floor is lit as if the
    # sphere were not there. Direct light from a point light is noise-free here, so the
    # images agree to rounding.
    without = render(write, SHADOW.format(ball="ball:scale(1e-6, 1e-6, 1e-6)", spp=4, opts=""), max_depth=2)
    with_ball = render(write, SHADOW.format(ball=INVISIBLE, spp=4, opts=""), name="b.lua", max_depth=2)
    assert without.mean() > 0.05
    assert np.allclose(with_ball, without, atol=1e-6)
    # And with no medium at all (an index-matched boundary alone), the same.
    bare = render(write, SHADOW.format(ball="ball:set_material(gr.material{transmit = 1, ior = 1})", spp=4,
                                       opts=""), name="c.lua", max_depth=2)
    assert np.allclose(bare, without, atol=1e-6)


def test_a_dielectric_boundary_refracts_and_a_medium_shadows(write):
    absorbing = "ball:set_material(gr.material{transmit = 1, ior = 1}); ball:set_medium(gr.medium{sigma_a = 3})"
    clear = render(write, SHADOW.format(ball=INVISIBLE, spp=4, opts=""), max_depth=2)
    dark = render(write, SHADOW.format(ball=absorbing, spp=4, opts=""), name="d.lua", max_depth=2)
    # The floor right under the ball (the image's centre) is in its shadow: dimmed by the
    # medium along the shadow ray, not blocked.
    c = (slice(9, 15), slice(9, 15))
    assert 0 < dark[c].mean() < 0.5 * clear[c].mean()
    glass = ("ball:set_material(gr.material{kd = {0, 0, 0}, transmit = 1, ior = 1.5}); "
             "ball:set_medium(gr.medium{density = 0})")
    bent = render(write, SHADOW.format(ball=glass, spp=4, opts=""), name="g.lua", max_depth=2)
    assert not np.allclose(bent, clear, atol=1e-3)   # seen through glass, the floor moves


def test_fog_fills_space_outside_solids(write):
    # An orthographic view of an emitting square 5 units away through fog: every camera ray
    # travels 5 in it, so the square is dimmed by exp(-sigma_t 5); around it, the fog
    # (infinite) hides the sky.
    lua = """
    local root = gr.node('root')
    local card = gr.rectangle('card')
    card:rotate('x', 90)
    card:scale(20, 20, 1)
    card:set_material(gr.material{kd = {0, 0, 0}, emission = {2, 2, 2}})
    root:add_child(card)
    gr.render(root, 'f.png', 16, 16, {0, 0, 5}, {0, 0, -1}, {0, 1, 0}, 30, {0, 0, 0}, {},
              {integrator = 'path', spp = 64, background = {1, 1, 1}, lens = {type = 'ortho'},
               medium = gr.medium{sigma_a = {0.1, 0.2, 0.3}}})
    """
    img = render(write, lua)
    within_noise(img, 2 * np.exp(-5 * np.array([0.1, 0.2, 0.3])))
    sky = render(write, lua.replace("card:scale(20, 20, 1)", "card:scale(1e-3, 1e-3, 1)"), name="sky.lua")
    assert sky.max() == 0


def test_renders_are_the_same_at_any_thread_count(write):
    lua = SHADOW.format(ball="ball:set_material(gr.material{transmit = 1, ior = 1}); "
                             "ball:set_medium(gr.medium{sigma_a = 0.5, sigma_s = {1, 2, 3}, g = 0.5})",
                        spp=4, opts=", medium = gr.medium{sigma_s = 0.05}")
    one = render(write, lua, threads=1)
    two = render(write, lua, threads=2)
    assert np.array_equal(one, two)
    assert np.isfinite(one).all() and one.mean() > 0


def test_henyey_greenstein_sampling_has_its_density():
    # Histogram of sampled cosines against the phase function integrated over each bin.
    rng = np.random.default_rng(3)
    for g in (-0.6, 0.0, 0.3, 0.9):
        u = rng.random(200000)
        c = np.array(_core.testing.hg_sample_cos(g, u))
        edges = np.linspace(-1, 1, 21)
        got = np.histogram(c, edges)[0] / len(u)

        def cdf(x):   # the CDF of cos theta under HG, in closed form
            if abs(g) < 1e-9:
                return (x + 1) / 2
            return (1 - g * g) / (2 * g) * (1 / np.sqrt(1 + g * g - 2 * g * x) - 1 / (1 + g))

        want = np.diff(cdf(edges))
        assert np.allclose(got, want, atol=4 * np.sqrt(want / len(u)) + 1e-4), g
        # ... and the phase function is normalised: 2 pi * integral over cos of p = 1.
        x = np.linspace(-1, 1, 200001)
        p = np.array(_core.testing.hg_phase(g, x))
        assert np.trapezoid(p, x) * 2 * math.pi == pytest.approx(1, rel=1e-4)


def test_the_schema_knows_the_medium(write):
    assert _core.Medium.fields == ("sigma_a", "sigma_s", "g")
    assert "medium" in _core.Material.fields
    s = _core.render_settings["medium"]
    assert s.type == _core.SettingType.medium and s.flag == "" and s.default is None
    job = load(write("m.lua", SHADOW.format(ball=INVISIBLE, spp=1, opts=", medium = gr.medium{sigma_s = 2}")))[0]
    assert job.options["medium"].sigma_s == (2.0, 2.0, 2.0)
    m = [m for m in job.flat.materials if m.medium is not None]
    assert len(m) == 1 and m[0].medium.sigma_a == (0.0, 0.0, 0.0) and m[0].transmit == (1.0, 1.0, 1.0)


def test_a_csg_solid_holds_a_medium(write):
    lua = """
    local root = gr.node('root')
    local a, b = gr.sphere('a'), gr.sphere('b')
    b:translate(0.8, 0, 0)
    local lens = gr.intersection('lens', a, b)
    lens:set_material(gr.material{kd = {0, 0, 0}, transmit = 1, ior = 1})
    lens:set_medium(gr.medium{sigma_a = 100})
    root:add_child(lens)
    gr.render(root, 'c.png', 16, 16, {0.4, 0, 4}, {0, 0, -1}, {0, 1, 0}, 30, {0, 0, 0}, {},
              {integrator = 'path', spp = 4, background = {1, 1, 1}})
    """
    img = render(write, lua)
    assert img[8, 8].max() < 1e-3 and img[0, 0].min() > 0.999   # black through the lens, sky around it


BAD = [
    ("gr.medium{sigma_a = -1}", "sigma_a: numbers >= 0 expected (per scene unit), got {-1, -1, -1}"),
    ("gr.medium{sigma_s = {1, 2}}", "sigma_s: "),
    ("gr.medium{g = 1}", "g: a number between -1 and 1 (exclusive) expected"),
    ("gr.medium{sigma = 1}", "unknown field 'sigma'"),
    ("gr.medium{density = 'smoke.vdb'}", "density: cannot find grid file 'smoke.vdb' (looked for "),
    ("gr.medium{density = -2}", "density: a number >= 0 expected, got -2"),
    ("gr.medium(3)", "argument 1 (medium): table expected, got the number 3"),
    ("gr.node('n'):set_medium(gr.medium{})", "set_medium: a geometry node (a closed solid) expected"),
    ("gr.sphere('s'):set_medium(gr.material{})", "argument 1 (medium): medium expected, got a material"),
    ("gr.sphere('s'):set_medium()", "argument 1 (medium)"),
]


@pytest.mark.parametrize("call, message", BAD, ids=[c for c, _ in BAD])
def test_bad_arguments_are_one_line_errors(write, call, message):
    p = write("bad.lua", f"local x = 1\n{call}\n")
    with pytest.raises(SceneError) as e:
        load(p)
    text = str(e.value)
    assert message in text and "\n" not in text
    assert e.value.line == 2


def test_a_render_option_medium_must_be_a_medium(write):
    p = write("o.lua", SHADOW.format(ball=INVISIBLE, spp=1, opts=", medium = gr.material{}"))
    with pytest.raises(SceneError, match=r"options.medium: a medium \(gr.medium\) expected, got a material"):
        load(p)


def test_the_cli_reports_a_bad_medium_on_one_line(write, tmp_path):
    import subprocess
    import sys
    p = write("bad.lua", "gr.medium{g = 2}\n")
    r = subprocess.run([sys.executable, "-m", "raytracer", str(p), "-o", str(tmp_path / "x.png")],
                       capture_output=True, text=True)
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"{p}:1: gr.medium: g: ")
