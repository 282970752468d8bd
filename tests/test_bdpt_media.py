"""Participating media under BDPT and MLT (ext/integrators/bdpt_media.{h,cpp}).

BDPT computes the same integral as the volumetric path tracer (tests/test_media.py) by
other strategies, so on the same scene their image means agree within their noise. The
noise of an image's mean comes from two renders with different seeds (as in
tests/test_bdpt.py): per pixel, (a - b)^2 / 2 estimates one render's variance, pixels are
independent, so the variance of the image mean is the mean of those over the pixel count.
The tolerance is 4.5 combined standard errors (a correct integrator fails about once in
10^5 seeds; the renders are seeded, so the result is the same every run), and each test
also checks that this tolerance is tight: under 2% of the mean (3% for the medium inside
glass and for MLT, the noisiest). Closed forms where there are some: a closed box of
emitters filled with a white medium is a furnace (every pixel exactly the walls'
emission), a point light inside an absorbing sphere lights the floor by exp(-sigma_a R)
of its inverse square, and at max_depth 2 BDPT's single scattering is the Whitted
integrator's marched one.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from bdpt_helpers import mean_and_se, render, room
from test_mlt import mlt_counts

LUMA = np.array([0.2126, 0.7152, 0.0722])


def agree(write, lua: str, path_spp: int, bdpt_spp: int, rows=slice(None), cols=slice(None), k=4.5, limit=0.02):
    """BDPT's and the path tracer's means over [rows, cols] within k combined standard
    errors, which must be under `limit` (2%) of the mean."""
    m_b, se_b, img = mean_and_se(write, lua.replace("INTEGRATOR", "bdpt").replace("SPP", str(bdpt_spp)),
                                 rows, cols)
    m_p, se_p, _ = mean_and_se(write, lua.replace("INTEGRATOR", "path").replace("SPP", str(path_spp)),
                               rows, cols)
    assert np.isfinite(img).all()
    tol = k * np.sqrt(se_b ** 2 + se_p ** 2)
    assert np.all(tol < limit * m_p), (tol, m_p)
    assert np.all(np.abs(m_b - m_p) <= tol), (m_b, m_p, tol)
    return m_b, m_p, tol


# The small room (bdpt_helpers.ROOM) with its ball near the front left corner, and MEDIUM:
# a sphere of participating medium behind an index-matched boundary, in front of the back
# wall (pixels 7..19 across, 8..21 down).
ROOM = room("0.3", "-0.55, -0.7, 0.3", max_depth=8, options="OPTIONS", inside="""\
cloud = gr.nh_sphere('cloud', {0.1, -0.25, -0.2}, 0.5)
cloud:set_material(gr.material{kd = {0, 0, 0}, transmit = 1, ior = 1})
cloud:set_medium(gr.medium{MEDIUM})
root:add_child(cloud)
""")
CLOUD = (slice(8, 22), slice(7, 20))   # the pixels the medium sphere covers


def room(medium: str, options: str = "") -> str:
    return ROOM.replace("MEDIUM", medium).replace("OPTIONS", options)


HOMOGENEOUS = "sigma_a = 0.6, sigma_s = 2.4, g = 0.3"
# A 3 x 3 x 3 density grid over the sphere's box, coloured coefficients (spectral tracking).
GRID = ("sigma_a = {0.4, 0.3, 0.2}, sigma_s = {1.5, 2.5, 4}, g = -0.2, density = {3, 3, 3, "
        "0, 0.5, 1, 0.2, 1.5, 0.4, 1, 2, 0.3, 0.6, 1.2, 0, 2, 1, 0.5, 0.1, 0.8, 1.6, "
        "0.3, 0.9, 0.4, 1.8, 0.2, 1.1, 0.7, 0.5, 1.3}")


@pytest.mark.slow
@pytest.mark.parametrize("medium", [HOMOGENEOUS, GRID], ids=["homogeneous", "grid"])
def test_a_medium_sphere_agrees_with_the_path_tracer(write, medium):
    # The whole image and the sphere's own pixels (where the medium's light is).
    lua = room(medium)
    agree(write, lua, path_spp=1024, bdpt_spp=256)
    agree(write, lua, path_spp=1024, bdpt_spp=256, rows=CLOUD[0], cols=CLOUD[1])


@pytest.mark.slow
def test_fog_filling_the_room_agrees_with_the_path_tracer(write):
    # The render option medium=: the camera, the lamp and every surface inside the fog.
    # (Measured: standard errors 0.29% and 0.20%, tolerance 1.6%.)
    lua = room("sigma_s = 0", ", medium = gr.medium{sigma_a = 0.05, sigma_s = 0.35, g = 0.5}")
    agree(write, lua, path_spp=2048, bdpt_spp=512)


def test_same_image_at_one_and_two_threads(write):
    for medium in (HOMOGENEOUS, GRID):
        lua = room(medium).replace("INTEGRATOR", "bdpt").replace("SPP", "4")
        one = render(write, lua, threads=1)
        two = render(write, lua, threads=2)
        assert np.array_equal(one, two)
        assert one[CLOUD].mean() > 0.05
        assert not np.array_equal(one, render(write, lua, threads=2, seed=5))


# A closed box of six inward-facing emitters (radiance 1, black), the camera inside it.
BOX = """
root = gr.node('root')
local glow = gr.material{kd = {0, 0, 0}, emission = {1, 1, 1}}
local function wall(name, rx, rz, tx, ty, tz)
  local r = gr.rectangle(name)
  r:scale(1.2, 1, 1.2)
  if rx ~= 0 then r:rotate('x', rx) end
  if rz ~= 0 then r:rotate('z', rz) end
  r:translate(tx, ty, tz)
  r:set_material(glow)
  root:add_child(r)
end
wall('floor', 0, 0, 0, -1.2, 0)
wall('ceiling', 180, 0, 0, 1.2, 0)
wall('back', 90, 0, 0, 0, -1.2)
wall('front', -90, 0, 0, 0, 1.2)
wall('left', 0, -90, -1.2, 0, 0)
wall('right', 0, 90, 1.2, 0, 0)
INSIDE
gr.render(root, 'f.png', 12, 12, {0, 0, 0.9}, {0, 0, -1}, {0, 1, 0}, 60, {0, 0, 0}, {},
  {integrator = 'INTEGRATOR', spp = 32, max_depth = 1000, background = {0, 0, 0}OPTIONS})
"""


FOGS = ["sigma_s = 1.5, g = 0", "sigma_s = {0.4, 1.2, 3}, g = 0.6"]


def furnace(integrator: str, fog: str) -> str:
    lua = BOX.replace("INSIDE", "").replace("INTEGRATOR", integrator)
    return lua.replace("OPTIONS", f", medium = gr.medium{{{fog}}}")


@pytest.mark.parametrize("fog", FOGS, ids=["isotropic", "coloured-forward"])
def test_a_white_medium_in_a_box_of_emitters_is_a_furnace(write, fog):
    """Walls of radiance 1 around a medium of albedo 1: the radiance is 1 everywhere, in
    every direction, so every pixel is 1 whatever the phase function and the channels'
    coefficients (optical sizes up to 7). Every strategy takes part: light subpaths start
    on the walls inside the fog and scatter in it, the camera's hit them or sample them.
    Each channel's image mean within 4.5 standard errors of 1 (the pixels' spread over
    the root of their number; measured: 0.3% grey, 0.9% for the coloured fog's blue, whose
    sigma_s of 3 makes the channel weights of spectral tracking spread most)."""
    img = render(write, furnace("bdpt", fog), width=24, height=24, spp=128)
    assert np.isfinite(img).all()
    px = img.reshape(-1, 3)
    se = px.std(axis=0) / math.sqrt(len(px))
    assert np.all(se < 0.015), se
    assert np.all(np.abs(px.mean(axis=0) - 1) <= 4.5 * se), (px.mean(axis=0), se)


@pytest.mark.parametrize("fog", FOGS, ids=["isotropic", "coloured-forward"])
def test_mlt_in_the_furnace(write, fog):
    """MLT's image luminance is b, the mean of 10^5 bootstrap BDPT samples: a BDPT
    sample's luminance in this furnace spreads by s = 0.8 (measured: a 32-sample pixel's
    0.135 times sqrt(32)), so b is within 4.5 s / sqrt(10^5) = 1.1% of 1. Its colour is the
    chains' (a few steps each here, each chain at one path depth, the depths' shares from
    one-strategy paths): each channel within 6% (the blue channel, sigma_s = 3, spreads
    most: 0.98-1.24 over four seeds; the paths themselves are checked below). The chains
    draw what the camera sees directly too (direct = 0), so that the mean is b alone."""
    img = render(write, furnace("mlt", fog).replace("max_depth = 1000", "max_depth = 1000, mlt = {direct = 0}"))
    assert np.isfinite(img).all()
    assert abs((img @ LUMA).mean() - 1) < 4.5 * 0.8 / math.sqrt(1e5), (img @ LUMA).mean()
    assert np.allclose(img.reshape(-1, 3).mean(axis=0), 1, atol=0.06), img.reshape(-1, 3).mean(axis=0)


@pytest.mark.parametrize("fog", FOGS, ids=["isotropic", "coloured-forward"])
def test_mlt_paths_of_one_strategy_in_the_furnace(write, monkeypatch, fog):
    """MLT's paths (ext/integrators/mlt.h): one depth, one strategy, a camera subpath of
    exactly t vertices and a light subpath of exactly s, medium vertices among them, with no
    Russian roulette, times the number of strategies. Their means depth by depth
    (depth_means), summed over the depths, estimate the image's mean colour without BDPT's
    every-strategy estimator: 1 in each channel (to max_depth 40: measured, 10^6 paths, at
    most 0.3% short). 4 10^5 paths; within 4.5 standard errors per channel, from the paths'
    own spread (each depth's mean square; the depths' paths are independent), which must be
    under 3%. Not the coloured fog's blue channel (sigma_s = 3): its paths' values are
    heavy-tailed (a strategy's MIS weight leaves out the free-flight densities, as BDPT's
    do), so its spread is dominated by a few paths and stays about 5% at 10^5 and 4 10^5
    paths; over 18 seeds at 10^5 its sum was 1.00 +- 0.015."""
    lua = furnace("mlt", fog).replace("max_depth = 1000", "max_depth = 40, mlt = {bootstrap = 400000, direct = 0}")
    c, _ = mlt_counts(write, monkeypatch, lua, spp=1)
    means, squares, paths = (np.array(c[k]) for k in ("depth_means", "depth_squares", "depth_paths"))
    total = means.sum(axis=0)
    se = np.sqrt(((squares - means ** 2) / paths[:, None]).sum(axis=0))
    channels = slice(None) if fog == FOGS[0] else slice(0, 2)
    total, se = total[channels], se[channels]
    assert np.all(se < 0.03), se
    assert np.all(np.abs(total - 1) <= 4.5 * se), (total, se)


# A point light (physical falloff: intensity pi c, ext/lights/light_sampler.h) at height
# H = 0.5 over a floor, at the centre of an index-matched sphere of radius R = 0.4 holding
# an absorbing medium; the camera looks straight down at the floor from 10 up, 3.2 to the
# side, clear of the sphere.
LAMP_IN_GLASS = """
root = gr.node('root')
floor = gr.rectangle('floor')
floor:scale(8, 1, 8)
floor:set_material(gr.material{kd = {0.5, 0.5, 0.5}})
root:add_child(floor)
shell = gr.nh_sphere('shell', {0, 0.5, 0}, 0.4)
shell:set_material(gr.material{kd = {0, 0, 0}, transmit = 1, ior = 1})
shell:set_medium(gr.medium{sigma_a = {SIGMA}})
root:add_child(shell)
gr.render(root, 'o.png', 16, 16, {3.2, 10, 0}, {0, -1, 0}, {0, 0, -1}, 30, {0, 0, 0},
  {gr.light({0, 0.5, 0}, {1, 1, 1}, {0, 0, 1})},
  {integrator = 'bdpt', spp = 256, max_depth = 2, background = {0, 0, 0}})
"""


def test_a_point_light_inside_an_absorbing_sphere(write):
    """Every path from the light leaves the sphere after exactly R, so the floor's radiance
    is the unshaded kd / pi * pi c cos / d^2 = kd c H / d^3 times exp(-sigma_a R), averaged
    here over the square of floor the camera sees (10 tan 15 deg each side of (3.2, 0, 0)).
    At max_depth 2 BDPT joins two strategies: the light sample at the floor (s = 1) and
    light tracing from the light to the camera (t = 1), each weighted by its density per
    unit floor area, the camera's 1 / 28.7 (the square's area) against the light's
    H / (4 pi d^3): light tracing takes most of the brightest floor, near the light, and
    its subpaths start inside the sphere's medium (media_at). Had they started outside it,
    the image would be 6% to 60% too bright (measured by breaking media_at). Within 0.1%
    (the filter's effect at the image's edges, against this mean over pixel centres) and
    4.5 standard errors of the two seeds' mean (under 0.5% of it)."""
    H, R, sigma = 0.5, 0.4, np.array([0.5, 1.5, 3.0])
    half = 10 * math.tan(math.radians(15))
    f = (np.arange(16 * 8) + 0.5) / (16 * 8) * 2 - 1
    x, z = np.meshgrid(3.2 + half * f, half * f)
    want = (0.5 * H / (x ** 2 + H ** 2 + z ** 2) ** 1.5).mean() * np.exp(-sigma * R)
    m, se, img = mean_and_se(write, LAMP_IN_GLASS.replace("SIGMA", ", ".join(map(str, sigma))))
    assert np.isfinite(img).all()
    assert np.all(se < 0.005 * m), (se, m)
    assert np.all(np.abs(m - want) <= 4.5 * se + 0.001 * want), (m, want, se)


# A glowing ball (an area light) inside an index-matched sphere of scattering medium, over
# a floor: the light's subpaths start in the medium.
GLOW = """
root = gr.node('root')
floor = gr.rectangle('floor')
floor:scale(3, 1, 3)
floor:set_material(gr.material{kd = {0.6, 0.6, 0.6}})
root:add_child(floor)
lamp = gr.nh_sphere('lamp', {0, 0.8, 0}, 0.25)
lamp:set_material(gr.material{kd = {0, 0, 0}, emission = {8, 8, 8}})
root:add_child(lamp)
shell = gr.nh_sphere('shell', {0, 0.8, 0}, 0.6)
shell:set_material(gr.material{kd = {0, 0, 0}, transmit = 1, ior = 1})
shell:set_medium(gr.medium{sigma_a = {0.1, 0.2, 0.4}, sigma_s = {1.2, 0.9, 0.6}, g = 0.4})
root:add_child(shell)
gr.render(root, 'o.png', 24, 24, {0, 1.5, 3}, {0, -0.9, -3}, {0, 1, 0}, 45, {0, 0, 0}, {},
  {integrator = 'INTEGRATOR', spp = SPP, max_depth = 8, background = {0, 0, 0}})
"""


def test_an_area_light_inside_a_medium_agrees_with_the_path_tracer(write):
    # (Measured: standard errors 0.37% and 0.15%, tolerance 1.8%.)
    agree(write, GLOW, path_spp=1024, bdpt_spp=512)


# A glass ball (ior 1.5) holding a scattering medium over a floor, lit by a rectangle: paths
# refract into it and scatter inside; BDPT also joins camera and light vertices inside it.
SMOKY_GLASS = """
root = gr.node('root')
floor = gr.rectangle('floor'); floor:scale(4, 1, 4)
floor:set_material(gr.material{kd = {0.6, 0.6, 0.6}}); root:add_child(floor)
lamp = gr.rectangle('lamp'); lamp:scale(0.6, 1, 0.6); lamp:rotate('x', 180); lamp:translate(0.5, 2.5, 0)
lamp:set_material(gr.material{kd = {0, 0, 0}, emission = {10, 10, 10}}); root:add_child(lamp)
ball = gr.nh_sphere('ball', {0, 0.7, 0}, 0.6)
ball:set_material(gr.material{kd = {0, 0, 0}, transmit = 1, ior = 1.5})
ball:set_medium(gr.medium{sigma_a = {0.2, 0.3, 0.6}, sigma_s = {1.5, 1.2, 0.9}, g = 0.3})
root:add_child(ball)
gr.render(root, 'o.png', 32, 32, {0, 1.5, 3}, {0, -0.7, -3}, {0, 1, 0}, 45, {0, 0, 0}, {},
  {integrator = 'INTEGRATOR', spp = SPP, max_depth = 10, background = {0, 0, 0}})
"""


@pytest.mark.slow
def test_a_medium_inside_glass_agrees_with_the_path_tracer(write):
    # A dielectric boundary refracts into the medium. (Measured: standard errors 0.49% and
    # 0.25%: BDPT's inside the ball the larger, its joins there weighted without the
    # distances' densities; tolerance 2.5%.)
    agree(write, SMOKY_GLASS, path_spp=2048, bdpt_spp=512, limit=0.03)


# tests/test_media_grids.py's ball of thin medium lit from the side (no surfaces but the
# invisible boundary and, for the area light, the lamp), at max_depth 2: single scattering.
BALL = """
root = gr.node('root')
ball = gr.nh_sphere('ball', {0, 0, 0}, 1)
ball:set_material(gr.material{kd = {0, 0, 0}, ks = {0, 0, 0}, transmit = 1, ior = 1})
ball:set_medium(gr.medium{sigma_a = {0.5, 0.2, 0.05}, sigma_s = {0.2, 0.5, 1.0}, g = 0.3DENSITY})
root:add_child(ball)
LAMP
gr.render(root, 'x.png', 24, 24, {0, 0, 4}, {0, 0, -1}, {0, 1, 0}, 35, {0, 0, 0}, LIGHTS,
          {integrator = 'INTEGRATOR', spp = SPP, max_depth = 2, background = {0, 0, 0}})
"""
POINT = ("", "{gr.light({2, 2, 2}, {10, 10, 10}, {1, 0, 0})}")
AREA = ("local lamp = gr.nh_sphere('lamp', {2, 2, 2}, 0.3)\n"
        "lamp:set_material(gr.material{kd = {0, 0, 0}, emission = {300, 300, 300}})\n"
        "root:add_child(lamp)", "{}")


@pytest.mark.parametrize("light", [POINT, AREA], ids=["point-light", "area-light"])
@pytest.mark.parametrize("density", ["", ", density = {2, 2, 2, 0, 1, 2, 1, 0.5, 2, 1.5, 0}"],
                         ids=["homogeneous", "grid"])
def test_single_scattering_is_whitteds(write, light, density):
    """max_depth counts medium vertices (Mitsuba's volpath): at 2, a path is camera, one
    medium vertex, light, which BDPT makes three ways (the light sample there, light
    tracing to the camera, and for the area light the camera's path hitting it), and the
    Whitted integrator marches (deterministic, within 1%: tests/test_media_grids.py). A
    second scattering would add ~10% (the ball's optical radius is up to 1.2)."""
    lamp, lights = light
    lua = BALL.replace("DENSITY", density).replace("LAMP", lamp).replace("LIGHTS", lights)
    whitted = render(write, lua.replace("INTEGRATOR", "whitted").replace("SPP", "4"), name="w.lua")
    m, se, img = mean_and_se(write, lua.replace("INTEGRATOR", "bdpt").replace("SPP", "64"))
    want = whitted.reshape(-1, 3).mean(axis=0)
    assert want.min() > 0.005
    assert np.all(np.abs(m - want) <= 4.5 * se + 0.01 * want), (m, want, se)
    assert np.all(se < 0.01 * want), (se, want)


def test_mlt_agrees_with_bdpt_on_a_medium(write):
    """The room with its lamp turned up to light the ceiling (no bright pixels: a sample's
    luminance spreads little). MLT's image mean is b, the mean target of n independent
    BDPT samples (10^5 bootstrap and 0.3 of the mutations large steps: tests/test_mlt.py),
    so its standard error is a BDPT sample's spread over sqrt(n), which BDPT's renders
    give (within pixels 64 times a pixel's variance, between pixels their spread, which
    the ceiling's bright patch over the lamp makes the larger: measured 0.026 and 0.18 at
    a mean of 0.21): within 4.5 of the combined errors of BDPT's mean luminance (2.8% of
    it), and the medium sphere's share of the image within 6% (~180 pixels at 256
    mutations each)."""
    lua = room(HOMOGENEOUS).replace("lamp:rotate('x', 180)\n", "").replace("lamp:translate(0, 0.99, 0)",
                                                                          "lamp:translate(0, 0.6, 0)")
    b1, b2 = (render(write, lua.replace("INTEGRATOR", "bdpt").replace("SPP", "64"), seed=s) @ LUMA for s in (1, 2))
    bdpt = (b1 + b2) / 2
    var_pixel = (b1 - b2) ** 2 / 2
    se_bdpt = np.sqrt(var_pixel.mean() / bdpt.size / 2)
    var_f = 64 * var_pixel.mean() + bdpt.var()
    n = 100000 + 0.3 * 256 * bdpt.size
    rgb = render(write, lua.replace("INTEGRATOR", "mlt").replace("SPP", "256"), seed=1)
    assert np.isfinite(rgb).all()
    mlt = rgb @ LUMA
    tol = 4.5 * np.sqrt(se_bdpt ** 2 + var_f / n)
    assert tol < 0.03 * bdpt.mean(), (tol, bdpt.mean())
    assert abs(mlt.mean() - bdpt.mean()) <= tol, (mlt.mean(), bdpt.mean(), tol)
    share_m, share_b = mlt[CLOUD].mean() / mlt.mean(), bdpt[CLOUD].mean() / bdpt.mean()
    assert share_m == pytest.approx(share_b, rel=0.06), (share_m, share_b)
