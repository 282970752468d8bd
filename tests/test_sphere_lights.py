"""Spherical point lights, gr.light(pos, colour, falloff, {radius=, samples=}): soft shadows
sampled by solid angle (ext/lights/sphere_light.h) with shadow-ray dimensions from the
core's sampler. Expected values come from symmetry and the point-light formula."""
from __future__ import annotations

import numpy as np
import pytest

from raytracer import driver as render_module
from raytracer.driver import RenderSettings, render_job

# A diffuse floor (top at y = 0) lit from straight above P = (0, 0, 0) by a light at
# (0, 5, 0). SLAB, when present, is a thin horizontal plate over x < 0 at y = 2: it hides
# exactly the x < 0 half of the light's cone from P. The camera looks at P from the side,
# under the plate, with a field of view so narrow that its one pixel is all but a point.
SCENE = """\
floor_m = gr.material({{0.8, 0.8, 0.8}}, {{0, 0, 0}}, 1)
root = gr.node('root')
floor = gr.nh_box('floor', {{-0.5, -1, -0.5}}, 1)
floor:scale(40, 1, 40)
floor:set_material(floor_m)
root:add_child(floor)
{slab}
gr.render(root, 'p.png', 1, 1, {{3, 0.4, 0}}, {{-3, -0.4, 0}}, {{0, 1, 0}}, 0.05, {{0, 0, 0}},
          {{gr.light({{0, 5, 0}}, {{1, 1, 1}}, {{1, 0, 0}}{shape})}}, {{spp = 64}})
"""
SLAB = """slab = gr.nh_box('slab', {-1, -0.5, -0.5}, 1)
slab:scale(20, 0.02, 20)
slab:translate(0, 2, 0)
root:add_child(slab)"""


def radiance(write, load, slab: bool, shape: str, **settings) -> float:
    job = load(write("p.lua", SCENE.format(slab=SLAB if slab else "", shape=shape)))[0]
    return float(render_job(job, RenderSettings(**settings)).image[0, 0, 0])


def test_point_light_value_is_the_classic_formula(write, load):
    # kd * colour * cos / (c0 + c1 d + c2 d^2) with cos = 1, d = 5 (the floor's normal is up).
    assert abs(radiance(write, load, False, "") - 0.8) < 1e-4


def test_an_unshadowed_sphere_light_gives_the_point_light_value(write, load):
    # Its directions fill a cone of half-angle asin(1/5) about the normal: the mean cosine
    # over a cone uniform in solid angle is (1 + cos_max) / 2.
    cos_max = np.sqrt(1 - 0.2**2)
    got = radiance(write, load, False, ", {radius = 1, samples = 16}")
    assert abs(got - 0.8 * (1 + cos_max) / 2) < 2e-3


def test_half_the_cone_hidden_gives_half_the_light(write, load):
    # The plate's edge runs through the cone's axis: by symmetry half the light gets through.
    full = radiance(write, load, False, ", {radius = 1, samples = 16}")
    half = radiance(write, load, True, ", {radius = 1, samples = 16}")
    assert abs(half / full - 0.5) < 0.03
    # A point light at the centre casts a hard edge right through the pixel: its samples on
    # the x < 0 side are dark, those on the other side fully lit (Sobol splits them 32/32).
    assert abs(radiance(write, load, True, "") - 0.4) < 1e-3


def test_a_tiny_sphere_is_a_point_light(write, load):
    assert abs(radiance(write, load, False, ", {radius = 1e-4, samples = 4}") - 0.8) < 1e-4


def test_soft_shadows_are_deterministic_across_threads_and_batches(write, load, monkeypatch):
    text = SCENE.format(slab=SLAB, shape=", {radius = 1, samples = 8}")
    text = text.replace("'p.png', 1, 1,", "'p.png', 24, 16,").replace("0.05, {0, 0, 0}", "30, {0, 0, 0}")
    job = load(write("q.lua", text))[0]
    ref = render_job(job, RenderSettings(spp=4, threads=1)).image
    monkeypatch.setattr(render_module, "BATCH_SAMPLES", 24 * 4 * 3 + 1)
    for threads in (1, 2):
        assert np.array_equal(render_job(job, RenderSettings(spp=4, threads=threads)).image, ref)


@pytest.mark.parametrize("shape, message", [
    ("{radius = -1}", "gr.light: argument 4 (sphere).radius: a radius >= 0 expected, got -1"),
    ("{radius = 1, samples = 0}", "gr.light: argument 4 (sphere).samples: number >= 1 expected, got 0"),
    ("{radious = 1}", "unknown field 'radious' (did you mean 'radius'?)"),
    ("5", "gr.light: argument 4 (sphere): table expected, got the number 5"),
])
def test_bad_sphere_fields(write, run_rt, tmp_path, shape, message):
    write("l.lua", f"l = gr.light({{0, 0, 0}}, {{1, 1, 1}}, {{1, 0, 0}}, {shape})\n")
    r = run_rt("l.lua", "-q", cwd=tmp_path)
    assert r.returncode == 2 and r.stderr.startswith("l.lua:1: ") and message in r.stderr, r.stderr
    assert r.stderr.count("\n") == 1
