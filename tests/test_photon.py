"""Photon mapping (integrator='photon', ext/integrators/photon.{h,cpp}): the caustic photon
map, through _core.CausticPhotons (its len, emitted, positions()), against closed forms, and
the caustic's energy against the path tracer (benchmarks/caustics.py).

The flux closed forms. A point light of colour c sends the flux 4 pi (pi c) (photon.h), each
photon carrying flux / N of it, uniformly over the sphere of directions. A photon is stored
where it lands on a surface with a diffuse (or other continuous) lobe after at least one
mirror or glass bounce, so:
  - point light at height h above a perfect mirror square of half-side a (reflect 1), a large
    diffuse ceiling above both: exactly the photons that hit the mirror are stored, on the
    ceiling, with their whole power. The square subtends the solid angle
        Omega = 4 asin(a^2 / (a^2 + h^2))
    at a point above its centre, so the stored power is 4 pi^2 c Omega / (4 pi) = pi c Omega,
    and the stored count is Binomial(N, Omega / (4 pi)).
  - an emissive disc (radius r, radiance L, facing down) at height h above an unbounded
    mirror, the diffuse ceiling above it: the disc sends pi L (pi r^2) down,
    cosine-distributed; after the mirror a photon goes on as if from the disc's mirror image
    2h below, and the share that hits the disc's own (black, absorbing) back is the
    form factor between two coaxial discs of radius r at distance D = 2h:
        F = (X - sqrt(X^2 - 4)) / 2,  X = 2 + D^2 / r^2
    (Siegel and Howell, coaxial parallel discs). The ceiling stores the rest:
    pi L pi r^2 (1 - F).
"""
from __future__ import annotations

import math
import sys
import types
from pathlib import Path

import numpy as np
import pytest

from raytracer import _core
from raytracer.api import load
from raytracer.driver import build_core_scene

BENCHMARKS = Path(__file__).resolve().parents[1] / "benchmarks"


def photon_map(write, lua: str, photons=100_000, max_depth=8, seed=0, threads=0):
    job = load(write("s.lua", lua))[0]
    return _core.CausticPhotons(build_core_scene(job), photons, max_depth, seed, threads)


RENDER = ("gr.render(root, 'o.png', 8, 8, {0, 3, 8}, {0, -3, -8}, {0, 1, 0}, 40, {0, 0, 0}, LIGHTS, "
          "{integrator = 'photon'})\n")
FLOOR = """
root = gr.node('root')
floor = gr.rectangle('floor')
floor:scale(10, 1, 10)
floor:set_material(gr.material{kd = {0.8, 0.8, 0.8}})
root:add_child(floor)
"""


def test_no_photons_are_stored_without_a_specular_surface(write):
    lua = FLOOR + """
ball = gr.sphere('ball')
ball:translate(0, 1, 0)
ball:set_material(gr.material{kd = {0.5, 0.2, 0.2}, ks = {0.4, 0.4, 0.4}, shininess = 40, roughness = 0.3})
root:add_child(ball)
lamp = gr.disc('lamp')
lamp:rotate('x', 180)
lamp:translate(0, 4, 0)
lamp:set_material(gr.material{kd = {0, 0, 0}, emission = {5, 5, 5}})
root:add_child(lamp)
""" + RENDER.replace("LIGHTS", "{gr.light({2, 3, 1}, {1, 1, 1}, {1, 0, 0})}")
    m = photon_map(write, lua, photons=20_000)
    assert m.emitted == 20_000
    assert len(m) == 0 and m.positions().shape == (0, 7)


GLASS_BALL = FLOOR + """
ball = gr.sphere('ball')
ball:translate(0, 1, 0)
ball:set_material(gr.material{kd = {0, 0, 0}, transmit = {1, 1, 1}, ior = 1.5})
root:add_child(ball)
""" + RENDER.replace("LIGHTS", "{gr.light({-1, 4, 0.5}, {1, 0.9, 0.8}, {1, 0, 0})}")


def test_glass_ball_stores_photons_on_the_floor_arriving_from_above(write):
    m = photon_map(write, GLASS_BALL, photons=50_000)
    p = m.positions()
    assert len(m) == len(p) > 1000
    assert np.allclose(p[:, 1], 0.0, atol=1e-6)        # on the floor, none on the (black) glass
    assert np.all(p[:, 6] > 0)                          # the direction it came from points up
    assert np.all(p[:, 3:6] > 0)
    # Power ratios are the light's colour (glass is white).
    assert np.allclose(p[:, 4] / p[:, 3], 0.9) and np.allclose(p[:, 5] / p[:, 3], 0.8)
    # The caustic is where the line from the light through the ball's centre meets the
    # floor, (1/3, 0, -1/6): the photons' centroid is there.
    centroid = np.average(p[:, [0, 2]], axis=0, weights=p[:, 3])
    assert np.hypot(centroid[0] - 1 / 3, centroid[1] + 1 / 6) < 0.1, centroid
    # Glass never weights a photon (the Fresnel split is taken by choosing reflection or
    # refraction, and flux is not scaled by (eta_i / eta_t)^2): each carries exactly the
    # emitted share of the light's flux 4 pi^2 c.
    assert np.allclose(p[:, 3], 4 * math.pi ** 2 / 50_000, rtol=1e-9)
    assert m.radius > 0


MIRROR_UNDER_POINT = """
root = gr.node('root')
mirror = gr.rectangle('mirror')
mirror:scale(A, 1, A)
mirror:set_material(gr.material{kd = {0, 0, 0}, reflect = {1, 1, 1}})
root:add_child(mirror)
ceiling = gr.rectangle('ceiling')
ceiling:rotate('x', 180)
ceiling:scale(1000, 1, 1000)
ceiling:translate(0, 3, 0)
ceiling:set_material(gr.material{kd = {0.5, 0.5, 0.5}})
root:add_child(ceiling)
""" + RENDER.replace("LIGHTS", "{gr.light({0, H, 0}, {0.6, 0.4, 0.2}, {1, 0, 0})}")


@pytest.mark.parametrize("a, h", [(1.0, 1.0), (0.5, 2.0)])
def test_stored_flux_of_a_point_light_over_a_mirror(write, a, h):
    n = 200_000
    m = photon_map(write, MIRROR_UNDER_POINT.replace("A", str(a)).replace("H", str(h)), photons=n)
    p = m.positions()
    omega = 4 * math.asin(a * a / (a * a + h * h))
    frac = omega / (4 * math.pi)
    assert abs(len(p) - n * frac) < 5 * math.sqrt(n * frac * (1 - frac))
    assert np.allclose(p[:, 1], 3.0) and np.all(p[:, 6] < 0)   # on the ceiling, arriving from below
    # Each stored photon carries the whole emitted share (the mirror is perfect).
    c = np.array([0.6, 0.4, 0.2])
    assert np.allclose(p[:, 3:6], 4 * math.pi ** 2 * c / n, rtol=1e-9)
    total = p[:, 3:6].sum(axis=0)
    rel = math.sqrt((1 - frac) / (n * frac))
    assert np.all(np.abs(total / (math.pi * c * omega) - 1) < 5 * rel), (total, math.pi * c * omega)
    # The mirror's reflections land inside the cone from the light's image (0, -h, 0)
    # through the square's edge: |x|, |z| <= a (3 + h) / h at the ceiling.
    assert np.all(np.abs(p[:, [0, 2]]) <= a * (3 + h) / h * (1 + 1e-6))


def test_max_depth_bounds_the_photon_paths(write):
    # Light -> mirror -> ceiling makes camera paths of 3 segments (photon.h): max_depth 2 stores none.
    lua = MIRROR_UNDER_POINT.replace("A", "1.0").replace("H", "1.0")
    assert len(photon_map(write, lua, photons=20_000, max_depth=2)) == 0
    assert len(photon_map(write, lua, photons=20_000, max_depth=3)) > 0


DISC_OVER_MIRROR = """
root = gr.node('root')
mirror = gr.rectangle('mirror')
mirror:scale(1000, 1, 1000)
mirror:set_material(gr.material{kd = {0, 0, 0}, reflect = {1, 1, 1}})
root:add_child(mirror)
lamp = gr.disc('lamp')
lamp:rotate('x', 180)
lamp:scale(R, 1, R)
lamp:translate(0, H, 0)
lamp:set_material(gr.material{kd = {0, 0, 0}, emission = {2, 2, 2}})
root:add_child(lamp)
ceiling = gr.rectangle('ceiling')
ceiling:rotate('x', 180)
ceiling:scale(1000, 1, 1000)
ceiling:translate(0, 2, 0)
ceiling:set_material(gr.material{kd = {0.5, 0.5, 0.5}})
root:add_child(ceiling)
""" + RENDER.replace("LIGHTS", "{}")


@pytest.mark.parametrize("r, h", [(0.5, 0.5), (0.3, 1.0)])
def test_stored_flux_of_an_area_light_over_a_mirror(write, r, h):
    n = 100_000
    m = photon_map(write, DISC_OVER_MIRROR.replace("R", str(r)).replace("H", str(h)), photons=n)
    p = m.positions()
    D = 2 * h
    X = 2 + D * D / (r * r)
    F = (X - math.sqrt(X * X - 4)) / 2
    flux = math.pi * 2.0 * math.pi * r * r
    assert np.allclose(p[:, 1], 2.0) and np.all(p[:, 6] < 0)
    assert np.allclose(p[:, 3], flux / n, rtol=1e-9)
    assert abs(len(p) / n - (1 - F)) < 5 * math.sqrt(F * (1 - F) / n)
    assert abs(p[:, 3].sum() / (flux * (1 - F)) - 1) < 5 * math.sqrt(F / ((1 - F) * n))


def test_photon_map_is_the_same_at_any_thread_count(write):
    one = photon_map(write, GLASS_BALL, photons=30_000, threads=1).positions()
    two = photon_map(write, GLASS_BALL, photons=30_000, threads=2).positions()
    assert np.array_equal(one, two)
    other = photon_map(write, GLASS_BALL, photons=30_000, seed=3).positions()
    assert not np.array_equal(one, other)


@pytest.mark.slow
def test_caustic_energy_agrees_with_the_path_tracer():
    """benchmarks/caustics.py's measure(): the caustic of scenes/caustics.lua by photon mapping
    against the path tracer, at 80x60 (path 2048 spp, photon 16 spp, the scene's 400k
    photons), about 8 s here. The ratio photon / path measured at seeds 1, 2, 3, 4: 1.021,
    1.009, 1.028, 0.981 (at 1024 spp the spread was 0.985-1.031; at 64x48 1.004-1.053, too
    close to 5%). The test runs seed 1."""
    sys.path.insert(0, str(BENCHMARKS))
    try:
        import caustics
    finally:
        sys.path.remove(str(BENCHMARKS))
    from raytracer import api
    real = caustics.api
    caustics.api = types.SimpleNamespace(render=lambda *a, **k: api.render(*a, seed=1, **k))
    try:
        m = caustics.measure((80, 60), 2048, 16)
    finally:
        caustics.api = real
    assert m["path"] > 0 and m["photon"] > 0
    assert abs(m["ratio"] - 1) < 0.05, m


# ---------------------------------------------------------------- render-option errors

BAD = ('root = gr.node("root")\ns = gr.nh_sphere("s", {0, 0, -5}, 1)\nroot:add_child(s)\n'
       'gr.render(root, "o.png", 12, 8, {0, 0, 0}, {0, 0, -1}, {0, 1, 0}, 40, {0.3, 0.3, 0.3}, {}, OPTS)\n')


@pytest.mark.parametrize("opts, message", [
    ("{integrator = 'photon', photons = 0}", "options.photons: number >= 1 expected, got 0"),
    ("{integrator = 'photon', photons = 2.5}", "options.photons: whole number expected, got 2.5"),
    ("{integrator = 'photon', photons = 1e9}", "photons: at most 100000000 expected, got 1000000000"),
    ("{integrator = 'photon', photon_k = 'a'}", "options.photon_k: number expected, got"),
    ("{integrator = 'photon', photon_k = 0}", "options.photon_k: number >= 1 expected, got 0"),
    ("{integrator = 'photon', photon_kk = 10}", "unknown field 'photon_kk' (did you mean 'photon_k'?)"),
    ("{integrator = 'fotons'}", "options.integrator: one of 'whitted', 'path', 'photon', 'bdpt', 'mlt', 'radiosity' expected, got 'fotons'"),
])
def test_bad_photon_options_are_one_line_errors(write, run_rt, tmp_path, opts, message):
    write("s.lua", BAD.replace("OPTS", opts))
    r = run_rt("s.lua", "-q", cwd=tmp_path)
    assert r.returncode == 2, r.stderr
    assert r.stderr.startswith("s.lua:4: gr.render: ") and message in r.stderr, r.stderr
    assert r.stderr.count("\n") == 1 and "Traceback" not in r.stderr
    assert not (tmp_path / "o.png").exists()


@pytest.mark.parametrize("flags, message", [
    (["--photons", "0"], "--photons"),
    (["--photon-k", "x"], "--photon-k"),
])
def test_bad_photon_flags_are_refused(write, run_rt, tmp_path, flags, message):
    write("s.lua", BAD.replace("OPTS", "{}"))
    r = run_rt("s.lua", "-q", "--integrator", "photon", *flags, cwd=tmp_path)
    assert r.returncode == 2 and message in r.stderr.splitlines()[-1], r.stderr
    assert "Traceback" not in r.stderr
    assert not (tmp_path / "o.png").exists()
