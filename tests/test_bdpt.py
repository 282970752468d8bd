"""Bidirectional path tracing (integrator='bdpt', ext/integrators/bdpt*.{h,cpp}).

Against the path tracer, which computes the same integral by other strategies: image means
agree within their own noise. The noise of an image's mean is estimated from two renders
with different seeds: per pixel, (a - b)^2 / 2 estimates a render's variance, pixels are
independent, so the variance of the image mean is the mean of those over the pixel count.
A tolerance of 4.5 combined standard errors fails a correct integrator about once in 10^5
runs (normal tails); the renders are seeded, so a result is the same every run anyway.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from bdpt_helpers import mean_and_se, render, room

from raytracer import _core
from raytracer.api import load
from raytracer.driver import RenderSettings, render_job


def agree(write, lua, tol_rel=0.0, path_spp=None, **settings):
    m_b, se_b, img = mean_and_se(write, lua.replace("INTEGRATOR", "bdpt"), **settings)
    m_p, se_p, _ = mean_and_se(write, lua.replace("INTEGRATOR", "path"), **settings, spp=path_spp)
    assert np.isfinite(img).all()
    tol = 4.5 * np.sqrt(se_b ** 2 + se_p ** 2) + tol_rel * m_p
    assert np.all(np.abs(m_b - m_p) <= tol), (m_b, m_p, tol)
    return m_b, m_p


# The small diffuse room (bdpt_helpers.ROOM) with its ball near the left wall.
DIFFUSE = room("0.35", "-0.3, -0.65, -0.2", max_depth=6)


def test_diffuse_room_agrees_with_the_path_tracer(write):
    agree(write, DIFFUSE.replace("SPP", "64"))


def test_same_image_at_one_and_two_threads(write):
    lua = DIFFUSE.replace("INTEGRATOR", "bdpt").replace("SPP", "8")
    one = render(write, lua, threads=1)
    two = render(write, lua, threads=2)
    assert np.array_equal(one, two)
    assert one.max() > 0.05
    assert not np.array_equal(one, render(write, lua, threads=2, seed=5))


def test_emitters_seen_directly_are_exact(write):
    """s = 0 with t = 2 is the only strategy for an emitter the camera sees: weight 1, so
    the lamp's own pixels show its emission exactly (and nothing is splatted on them:
    light tracing never reaches an emitter's front from the emitter's own light)."""
    lua = DIFFUSE.replace("INTEGRATOR", "bdpt").replace("SPP", "4").replace("{0, 0, 3.4}, {0, 0, -1}", "{0, 0, 0}, {0, 1, 0}").replace("{0, 1, 0}, 40", "{0, 0, 1}, 20")
    img = render(write, lua)
    assert np.allclose(img[8:16, 8:16], 12.0, rtol=1e-5)


# A point light lights the ceiling only (an opaque shelf hides the room below from it): the
# mirror and glass balls on the floor get light only after a diffuse bounce, a path the
# path tracer finds as well as BDPT, so both must agree. The camera sees both balls.
SPECULAR = """
root = gr.node('root')
local grey = gr.material{kd = {0.7, 0.7, 0.7}}
floor = gr.rectangle('floor')
floor:scale(4, 1, 4)
floor:set_material(grey)
root:add_child(floor)
ceiling = gr.rectangle('ceiling')
ceiling:scale(4, 1, 4)
ceiling:rotate('x', 180)
ceiling:translate(0, 3, 0)
ceiling:set_material(grey)
root:add_child(ceiling)
shelf = gr.rectangle('shelf')
shelf:scale(1.5, 1, 1.5)
shelf:translate(0, 2.4, 0)
shelf:set_material(gr.material{kd = {0.5, 0.5, 0.5}})
root:add_child(shelf)
mirror = gr.sphere('mirror')
mirror:scale(0.6, 0.6, 0.6)
mirror:translate(-0.8, 0.6, 0)
mirror:set_material(gr.material{kd = {0, 0, 0}, reflect = {0.9, 0.9, 0.9}})
root:add_child(mirror)
glass = gr.sphere('glass')
glass:scale(0.6, 0.6, 0.6)
glass:translate(0.8, 0.6, 0.3)
glass:set_material(gr.material{kd = {0, 0, 0}, transmit = {1, 1, 1}, ior = 1.5})
root:add_child(glass)
gr.render(root, 'o.png', 24, 18, {0, 1.2, 5}, {0, -0.5, -5}, {0, 1, 0}, 45, {0, 0, 0},
  {gr.light({0, 2.7, 0}, {3, 3, 3}, {0, 0, 1})},
  {integrator = 'INTEGRATOR', spp = 64, max_depth = 8, background = {0, 0, 0}})
"""


def test_point_light_mirror_and_glass_agree_with_the_path_tracer(write):
    # The path tracer finds the glass ball's caustic (of the lit ceiling) by chance: its
    # image mean is ~7 times noisier than BDPT's at the same spp, so it takes 16 times more.
    # Then the tolerance (4.5 standard errors) is ~9% of the mean.
    agree(write, SPECULAR, path_spp=1024)


def ceiling_radiance(width, fov, h, H, R, kd, sub=8):
    """Each pixel's mean radiance (sub x sub film positions) of the ceiling seen straight up
    from below: direct light and the mirror image's (see the test)."""
    t = math.tan(math.radians(fov) / 2)
    f = (np.arange(width * sub) + 0.5) / (width * sub)
    sx, sy = np.meshgrid((2 * f - 1) * t, (1 - 2 * f) * t)   # the ceiling point, 1 above the eye
    r2 = sx ** 2 + sy ** 2
    direct = math.pi * (H - h) / (r2 + (H - h) ** 2) ** 1.5            # pi c cos / d^2, c = 1
    reflected = R * math.pi * (H + h) / (r2 + (H + h) ** 2) ** 1.5
    def px(a):
        return a.reshape(width, sub, width, sub).mean(axis=(1, 3)) * kd / math.pi
    return px(direct), px(reflected)


def test_point_light_reflected_by_a_mirror(write):
    """A path the path tracer cannot make: point light -> mirror -> diffuse ceiling -> camera
    (a delta light seen through a delta BSDF): only light tracing (t = 1) makes it. A
    physical point light (falloff {0, 0, 1}, colour c: intensity pi c, ext/lights/
    light_sampler.h) at height h over a mirror square (reflect R) lights the ceiling at
    height H directly, pi c cos / d^2, and as its mirror image 2h lower, R pi c cos / d'^2
    (the mirror is wide enough for every point the camera sees). With max_depth 3 nothing
    else reaches the ceiling, whose radiance is kd / pi E. The reflected share is ~17% of the
    image and comes from the ~1700 light subpaths (of 262144) that reach the visible ceiling
    by the mirror: its relative noise ~2.5%, the image mean's ~0.45%; tolerance 1.5%."""
    lua = """
root = gr.node('root')
ceiling = gr.rectangle('ceiling')
ceiling:scale(6, 1, 6)
ceiling:rotate('x', 180)
ceiling:translate(0, 3, 0)
ceiling:set_material(gr.material{kd = {0.5, 0.5, 0.5}})
root:add_child(ceiling)
mirror = gr.rectangle('mirror')
mirror:scale(1.5, 1, 1.5)
mirror:set_material(gr.material{kd = {0, 0, 0}, reflect = {0.8, 0.8, 0.8}})
root:add_child(mirror)
gr.render(root, 'o.png', 16, 16, {0, 2, 0}, {0, 1, 0}, {0, 0, -1}, 90, {0, 0, 0},
  {gr.light({0, 1, 0}, {1, 1, 1}, {0, 0, 1})},
  {integrator = 'INTEGRATOR', spp = 1024, max_depth = 3, background = {0, 0, 0}})
"""
    direct, reflected = ceiling_radiance(16, 90, h=1.0, H=3.0, R=0.8, kd=0.5)
    bdpt = render(write, lua.replace("INTEGRATOR", "bdpt"))
    path = render(write, lua.replace("INTEGRATOR", "path"))
    assert np.isfinite(bdpt).all()
    assert path.mean() == pytest.approx(direct.mean(), rel=0.005)   # the path tracer misses the mirror's share
    assert bdpt.mean() == pytest.approx(direct.mean() + reflected.mean(), rel=0.015)


def test_the_option_parses_everywhere(write, tmp_path):
    assert "bdpt" in _core.IntegratorKind.__members__
    s = _core.render_settings
    assert s["max_depth"].defaults["bdpt"] == 16
    assert s["tonemap"].defaults["bdpt"] == "srgb"
    from raytracer.cli import parser
    assert parser().parse_args(["scene.lua", "--integrator", "bdpt"]).integrator == "bdpt"
    job = load(write("s.lua", DIFFUSE.replace("INTEGRATOR", "bdpt").replace("SPP", "1")))[0]
    from raytracer.driver import resolve
    assert resolve(job, RenderSettings()).integrator == "bdpt"
    assert resolve(job, RenderSettings(integrator="path")).integrator == "path"


def test_spherical_point_lights_warn_once(write):
    lua = DIFFUSE.replace("INTEGRATOR", "bdpt").replace("SPP", "1").replace(
        "{0, 0, 0}, {},", "{0, 0, 0}, {gr.light({0, 0.5, 0}, {1, 1, 1}, {1, 0, 0}, {radius = 0.1})},")
    job = load(write("s.lua", lua))[0]
    with pytest.warns(UserWarning, match="spherical point lights") as caught:
        img = render_job(job, RenderSettings()).image
    assert len(caught) == 1 and np.isfinite(img).all()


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
gr.render(root, 'f.png', 24, 24, {0, 0, 5}, {0, 0, -1}, {0, 1, 0}, 40, {0, 0, 0}, {},
  {integrator = 'bdpt', spp = 32, max_depth = 50, background = {0.5, 0.5, 0.5}})
"""


def test_white_furnace(write):
    """Surfaces of albedo 1 (a ball and a box, which light each other) under a uniform sky
    of radiance 0.5 send back exactly 0.5 everywhere: every strategy's weight and every
    bounce's energy together add up, or the image is not flat."""
    mean, se, img = mean_and_se(write, FURNACE)
    assert np.all(np.abs(mean - 0.5) <= 4.5 * se + 1e-4), (mean, se)
    assert np.abs(img - 0.5).max() < 0.1   # no pixel far off: no missing or doubled strategy
