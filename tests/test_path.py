"""The path tracer (integrator='path', ext/integrators/path.cpp) against closed forms.

- Furnace: inside a uniform background of radiance B, a surface that conserves energy
  exactly (albedo 1 Lambert, smooth glass) is invisible: every pixel's expectation is B.
  A single-scattering GGX conductor loses a little energy (its multiple bounces between
  microfacets are missing), so its pixels are <= B.
- Direct light (max_depth = 2): a Lambertian point (kd) facing an emitter of radiance L
  shows L_o = kd / pi * E, with E the irradiance:
      disc of radius r at height h on the axis        E = pi L r^2 / (r^2 + h^2)
      sphere of radius r, centre at distance d         E = pi L (r / d)^2
      rectangle (half-sizes a, b) at height h above    E = L int int h^2 / (x^2 + y^2 + h^2)^2 dx dy
                                                       (numpy Gauss-Legendre)
  Light sampling and BSDF sampling both find these emitters; only a correct MIS
  combination (weights summing to 1) gives the closed form.
- A classic point light of colour c, falloff {1, 0, 0}, over a Lambertian plane: c kd cos
  (the Whitted brightness, lights/light_sampler.h).
Every scene is seen by a narrow pinhole camera looking straight down at the point the
closed form is for, so the pixels see (within 1e-4) that one value.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from raytracer import _core
from raytracer.api import load
from raytracer.driver import RenderSettings, render_job


def render(write, lua: str, name="s.lua", **settings) -> np.ndarray:
    job = load(write(name, lua))[0]
    return render_job(job, RenderSettings(**settings)).image.astype(np.float64)


# ---------------------------------------------------------------- MIS weights

def test_power_heuristic_weights_sum_to_one():
    rng = np.random.default_rng(3)
    a = np.exp(rng.uniform(-12, 12, 2000))
    b = np.exp(rng.uniform(-12, 12, 2000))
    for x, y in zip(a, b):
        w1, w2 = _core.testing.power_heuristic(x, y), _core.testing.power_heuristic(y, x)
        assert abs(w1 + w2 - 1) < 1e-12
        assert abs(w1 - x * x / (x * x + y * y)) < 1e-12
    for y in (0.0, 1e-9, 1.0, 1e9):
        assert _core.testing.power_heuristic(0.0, y) == 0.0
    assert _core.testing.power_heuristic(1.0, 0.0) == 1.0   # the other strategy cannot produce it


# ---------------------------------------------------------------- furnace

FURNACE = """
root = gr.node('root')
s = gr.sphere('s')
s:set_material(gr.material(MATERIAL))
root:add_child(s)
gr.render(root, 'o.png', 32, 32, {0, 0, 3.2}, {0, 0, -1}, {0, 1, 0}, 40, {0, 0, 0}, {},
  {integrator = 'path', spp = SPP, max_depth = 64, background = 0.5})
"""


def furnace(write, material: str, spp: int):
    """Two renders with different seeds, a and b. Returns a, a per-pixel sigma and a mask
    of the pixels well inside the sphere's silhouette. The difference of two independent
    estimates has variance 2 sigma^2 whatever their expectation, so sigma comes from a - b,
    pooled over rings of equal distance from the image centre (the noise grows toward the
    grazing rim, and every pixel of a ring sees the sphere alike)."""
    lua = FURNACE.replace("MATERIAL", material).replace("SPP", str(spp))
    a = render(write, lua, seed=1)
    b = render(write, lua, seed=2)
    h = a.shape[0]
    ys, xs = np.mgrid[0:h, 0:h] + 0.5
    r = np.hypot(xs - h / 2, ys - h / 2)
    ring = (r / 2).astype(int)
    diff = (a - b).mean(axis=2)
    var = np.bincount(ring.ravel(), weights=(diff ** 2).ravel()) / np.bincount(ring.ravel()) / 2
    sigma = np.sqrt(var)[ring][..., None]
    # The sphere (radius 1, seen from 3.2) covers a disc of angular radius asin(1 / 3.2).
    t = math.tan(math.radians(20)) / (h / 2)
    inside = np.arctan(r * t) < math.asin(1 / 3.2) - 2 * t
    return a, sigma, inside


def check_furnace(a, sigma, inside, expected=0.5, spp=64):
    """Per pixel within 6 sigma of `expected`, and (returned) the mean over the sphere with its
    standard error. Smooth glass is noiseless but for rare paths that Russian roulette ends
    (a sample of 0 where the others give 0.5): a ring's pooled sigma can miss those, so sigma
    is at least one such sample's share of a pixel, 0.5 / spp."""
    sigma = np.maximum(sigma, expected / spp)
    assert np.all(np.abs(a - expected) <= 6 * sigma + 1e-6), np.abs((a - expected) / sigma).max()
    m = float(a[inside].mean())
    se = float(np.sqrt((sigma[inside, 0] ** 2).mean() / inside.sum()))
    return m, se


@pytest.mark.parametrize("material", ["{kd = {1, 1, 1}}", "{kd = {0, 0, 0}, transmit = {1, 1, 1}, ior = 1.5}"])
def test_furnace_energy_conserving_sphere_is_invisible(write, material):
    a, sigma, inside = furnace(write, material, 64)
    assert inside.sum() > 200 and (sigma[inside] > 0).mean() > 0.5   # noisy: the test means something
    m, se = check_furnace(a, sigma, inside)
    # The mean within 1% and within 5 standard errors.
    assert abs(m - 0.5) < 0.005 and abs(m - 0.5) < 5 * se + 1e-5, (m, se)
    # The outer ring (grazing incidence: where lost or doubled paths would show first).
    h = a.shape[0]
    ys, xs = np.mgrid[0:h, 0:h] + 0.5
    r = np.hypot(xs - h / 2, ys - h / 2)
    outer = inside & (r > np.percentile(r[inside], 75))
    se_outer = float(np.sqrt((sigma[outer, 0] ** 2).mean() / outer.sum()))
    assert abs(a[outer].mean() - 0.5) < 5 * se_outer + 1e-5


def ggx_conductor_albedo(cos_o, alpha, n=128):
    """The albedo of a white single-scattering GGX conductor seen at cos_o: the integral
    over microfacet normals m (density D(m) cos(theta_m)) of G(wo, wi) (wo.m) / (cos_o cos_m)
    where wi, the mirror of wo about m, is above the surface (Walter et al. 2007), by
    Gauss-Legendre in theta_m and the trapezoid rule in phi, in numpy."""
    x, w = np.polynomial.legendre.leggauss(n)
    tm = (x + 1) * math.pi / 4
    wt = w * math.pi / 4
    ph = (np.arange(2 * n) + 0.5) * 2 * math.pi / (2 * n)
    T, P = np.meshgrid(tm, ph, indexing="ij")
    m = np.stack([np.sin(T) * np.cos(P), np.sin(T) * np.sin(P), np.cos(T)], axis=-1)
    wo = np.array([math.sqrt(max(0.0, 1 - cos_o ** 2)), 0.0, cos_o])
    om = m @ wo
    wi = 2 * om[..., None] * m - wo
    a2 = alpha * alpha
    D = a2 / (math.pi * (np.cos(T) ** 2 * (a2 - 1) + 1) ** 2)

    def g1(v_n):
        t2 = np.maximum(0.0, 1 - v_n ** 2) / np.maximum(v_n ** 2, 1e-300)
        return 2 / (1 + np.sqrt(1 + a2 * t2))
    ok = (om > 0) & (wi[..., 2] > 0)
    integrand = np.where(ok, D * g1(cos_o) * g1(wi[..., 2]) * om / cos_o, 0.0)
    return float((integrand * np.sin(T) * wt[:, None] * (2 * math.pi / (2 * n))).sum())


def test_furnace_rough_conductor_shows_its_albedo(write):
    """reflect 1, roughness 0.3 (alpha 0.09). A camera ray reflected off a convex sphere
    never meets it again, so in the furnace each pixel's expectation is 0.5 times the
    conductor's albedo at that pixel's viewing angle: single-scattering GGX loses energy
    (its bounces between facets are missing), a little at normal incidence and more at
    grazing angles. The albedo comes from numpy quadrature (ggx_conductor_albedo).
    Measured (64 spp, seeds 1 and 2): the sphere's pixels average 0.4933 (standard error
    0.00016) where the albedo predicts 0.4931; the albedo is 0.991 at normal incidence
    (GGX's tail beyond 45 degrees mirrors below the horizon), 0.912 at cos 0.2."""
    a, sigma, inside = furnace(write, "{kd = {0, 0, 0}, reflect = {1, 1, 1}, roughness = 0.3}", 64)
    h = a.shape[0]
    tan = math.tan(math.radians(20))
    ys, xs = np.mgrid[0:h, 0:h] + 0.5
    d = np.stack([(xs / h * 2 - 1) * tan, (1 - ys / h * 2) * tan, -np.ones_like(xs)], axis=-1)
    d /= np.linalg.norm(d, axis=-1, keepdims=True)
    eye = np.array([0.0, 0.0, 3.2])
    b = d @ eye
    t = -b - np.sqrt(np.maximum(0.0, b * b - (eye @ eye - 1)))   # the nearer root of |eye + t d| = 1
    cos_o = -(d * (eye + t[..., None] * d)).sum(-1)
    table_cos = np.linspace(0.05, 1.0, 24)
    table = np.array([ggx_conductor_albedo(c, 0.09) for c in table_cos])
    expected = 0.5 * np.interp(cos_o, table_cos, table)
    m = float(a[inside].mean())
    se = float(np.sqrt((sigma[inside, 0] ** 2).mean() / inside.sum()))
    e = float(expected[inside].mean())
    assert e < 0.5 and m < 0.5 - 5 * se                       # it does lose energy, measurably
    assert abs(m - e) < 5 * se + 1e-4, (m, e, se)               # exactly as much as the albedo says
    assert np.all(a <= 0.5 + 6 * sigma + 1e-6)                  # and gains none anywhere


def test_furnace_rough_glass_creates_no_energy(write):
    """transmit 1, roughness 0.3: like the rough conductor, single-scattering GGX glass may
    lose energy but can never be brighter than what surrounds it. Before bsdf.h rejected
    reflections sampled below the surface and refractions above it, image means were
    0.52-0.60 with fireflies up to 40 (64 spp, seeds 1-4); since, 0.482-0.483 (seeds 1-3).
    Its pixels stay noisy (rare weights near 2 / alpha through grazing
    facets: the normals are drawn from D cos, not the visible normals), so only the mean is
    checked."""
    a, sigma, inside = furnace(write, "{kd = {0, 0, 0}, transmit = {1, 1, 1}, ior = 1.5, roughness = 0.3}", 64)
    assert a.mean() < 0.5


# ---------------------------------------------------------------- direct light: MIS against closed forms

FLOOR = """
root = gr.node('root')
floor = gr.rectangle('floor')
floor:scale(20, 1, 20)
floor:set_material(gr.material{kd = {KD, KD, KD}})
root:add_child(floor)
"""
CAMERA = """
gr.render(root, 'o.png', 8, 8, {0, EYE, 0}, {0, -1, 0}, {0, 0, -1}, 4, {0, 0, 0}, LIGHTS,
  {integrator = 'path', spp = SPP, max_depth = DEPTH, background = 0})
"""


def lit_floor(write, emitter: str, kd=0.5, eye=0.3, spp=512, depth=2, lights="{}", seed=0, fov=4):
    lua = (FLOOR.replace("KD", str(kd)) + emitter +
           CAMERA.replace("EYE", str(eye)).replace("SPP", str(spp)).replace("DEPTH", str(depth))
           .replace("LIGHTS", lights).replace("{0, 0, -1}, 4,", f"{{0, 0, -1}}, {fov},"))
    img = render(write, lua, seed=seed)
    px = img.mean(axis=2).ravel()
    assert np.allclose(img[..., 0], img[..., 1]) and np.allclose(img[..., 0], img[..., 2])
    return float(px.mean()), float(px.std() / math.sqrt(px.size))


def rectangle_irradiance(L, a, b, h, n=200):
    x, w = np.polynomial.legendre.leggauss(n)
    X, Y = np.meshgrid(a * x, b * x, indexing="ij")
    W = np.outer(a * w, b * w)
    return L * float((W * h * h / (X ** 2 + Y ** 2 + h * h) ** 2).sum())


def check(mean, se, expected):
    assert abs(mean - expected) < 4 * se + 2e-4 * expected, (mean, se, expected)
    assert se < 0.01 * expected   # the check is meaningful: the error is under 1%


@pytest.mark.parametrize("r, h, L", [(0.5, 1.0, 4.0),    # small and far: light sampling does the work
                                     (3.0, 0.5, 1.0)])   # wide and near: BSDF sampling does
def test_disc_light_on_a_lambertian_floor(write, r, h, L):
    emitter = f"""
lamp = gr.disc('lamp')
lamp:rotate('x', 180)
lamp:scale({r}, 1, {r})
lamp:translate(0, {h}, 0)
lamp:set_material(gr.material{{kd = {{0, 0, 0}}, emission = {{{L}, {L}, {L}}}}})
root:add_child(lamp)
"""
    mean, se = lit_floor(write, emitter, kd=0.5, eye=h / 2)
    E = math.pi * L * r * r / (r * r + h * h)
    check(mean, se, 0.5 / math.pi * E)


def test_rectangle_light_on_a_lambertian_floor(write):
    a, b, h, L = 0.6, 0.3, 1.0, 5.0
    emitter = f"""
lamp = gr.rectangle('lamp')
lamp:rotate('x', 180)
lamp:scale({a}, 1, {b})
lamp:translate(0, {h}, 0)
lamp:set_material(gr.material{{kd = {{0, 0, 0}}, emission = {{{L}, {L}, {L}}}}})
root:add_child(lamp)
"""
    mean, se = lit_floor(write, emitter, kd=0.8, eye=0.5)
    E = rectangle_irradiance(L, a, b, h)
    # The quadrature against the closed form for a point under a corner of a rectangle
    # (four quarter rectangles): E = L/2 sum [x/sqrt(x^2+h^2) atan(y/sqrt(x^2+h^2)) + (x<->y)].
    def corner(x, y):
        return 0.5 * L * (x / math.hypot(x, h) * math.atan(y / math.hypot(x, h)) +
                          y / math.hypot(y, h) * math.atan(x / math.hypot(y, h)))
    assert abs(E - 4 * corner(a, b)) < 1e-9 * E
    check(mean, se, 0.8 / math.pi * E)


@pytest.mark.parametrize("r, d", [(0.3, 1.5), (0.8, 1.2)])
def test_sphere_light_on_a_lambertian_floor(write, r, d):
    L = 3.0
    emitter = f"""
lamp = gr.sphere('lamp')
lamp:scale({r}, {r}, {r})
lamp:translate(0, {d}, 0)
lamp:set_material(gr.material{{kd = {{0, 0, 0}}, emission = {{{L}, {L}, {L}}}}})
root:add_child(lamp)
"""
    # The eye just above the floor: see test_area_light_does_not_depend_on_the_camera_distance.
    mean, se = lit_floor(write, emitter, kd=0.5, eye=0.02)
    check(mean, se, 0.5 / math.pi * math.pi * L * (r / d) ** 2)


@pytest.mark.parametrize("shape, eye", [("disc", 10.0), ("sphere", 3.0), ("sphere", 10.0)])
def test_area_light_does_not_depend_on_the_camera_distance(write, shape, eye):
    """The floor point at the origin, an emitter of radius 0.5 centred at (1, 1, 0): what the
    point receives cannot depend on how far away the camera looking at it is. The expected
    values are the closed form (sphere: pi L (r/d)^2 cos 45 degrees, d = sqrt 2) and a numpy
    quadrature (the disc facing down, off axis)."""
    L = 3.0
    if shape == "disc":
        emitter = ("lamp = gr.disc('lamp')\nlamp:rotate('x', 180)\nlamp:scale(0.5, 1, 0.5)\n"
                   "lamp:translate(1, 1, 0)\n")
        x, w = np.polynomial.legendre.leggauss(100)
        rr, wr = 0.25 * (x + 1), 0.25 * w
        phi = (np.arange(256) + 0.5) * 2 * math.pi / 256
        R, P = np.meshgrid(rr, phi, indexing="ij")
        d2 = (1 + R * np.cos(P)) ** 2 + 1 + (R * np.sin(P)) ** 2
        E = L * float((R / d2 ** 2 * np.outer(wr, np.full(256, 2 * math.pi / 256))).sum())  # cos cos / d^2, h = 1
    else:
        emitter = "lamp = gr.sphere('lamp')\nlamp:scale(0.5, 0.5, 0.5)\nlamp:translate(1, 1, 0)\n"
        E = math.pi * L * 0.25 / 2 * math.cos(math.pi / 4)
    emitter += f"lamp:set_material(gr.material{{kd = {{0, 0, 0}}, emission = {{{L}, {L}, {L}}}}})\nroot:add_child(lamp)\n"
    near, se_near = lit_floor(write, emitter, kd=0.5, eye=0.02, spp=1024)
    check(near, se_near, 0.5 / math.pi * E)
    far, se_far = lit_floor(write, emitter, kd=0.5, eye=eye, spp=1024, fov=0.2)   # the same footprint size
    check(far, se_far, 0.5 / math.pi * E)


@pytest.mark.parametrize("kd", [1.0, 0.5])
def test_classic_point_light_keeps_its_whitted_brightness(write, kd):
    # c * kd * cos(theta); cos within the 4-degree view of a point 2 below the light: > 0.9995.
    c = (0.7, 0.5, 0.3)
    lua = (FLOOR.replace("KD", str(kd)) +
           CAMERA.replace("EYE", "1").replace("SPP", "4").replace("DEPTH", "2")
           .replace("LIGHTS", "{gr.light({0, 2, 0}, {0.7, 0.5, 0.3}, {1, 0, 0})}"))
    img = render(write, lua)
    for ch in range(3):
        assert np.all(np.abs(img[..., ch] - c[ch] * kd) <= 6e-4 * c[ch] * kd), img[..., ch]
    # With 1/d^2 falloff the same light at distance 2 is a quarter as bright.
    lua = lua.replace("{1, 0, 0}", "{0, 0, 1}")
    img = render(write, lua, name="q.lua")
    assert np.allclose(img[..., 0], 0.7 * kd / 4, rtol=1.2e-3)   # cos^3 here: > 0.9991


# ---------------------------------------------------------------- max_depth

MAX_DEPTH_SCENE = """
root = gr.node('root')
floor = gr.rectangle('floor')
floor:scale(20, 1, 20)
floor:set_material(gr.material{kd = {0.6, 0.6, 0.6}})
root:add_child(floor)
lamp = gr.disc('lamp')
lamp:rotate('x', 180)
lamp:translate(0, 1, 0)
lamp:set_material(gr.material{kd = {0, 0, 0}, emission = {2, 2, 2}})
root:add_child(lamp)
gr.render(root, 'o.png', 32, 32, {0, 0.4, 2.5}, {0, 0, -1}, {0, 1, 0}, 60, {0, 0, 0}, {},
  {integrator = 'path', spp = 16, max_depth = DEPTH, background = 0})
"""


def test_max_depth_one_shows_only_emitters_and_two_adds_direct_light(write):
    one = render(write, MAX_DEPTH_SCENE.replace("DEPTH", "1"))
    two = render(write, MAX_DEPTH_SCENE.replace("DEPTH", "2"), name="t.lua")
    floor_rows = slice(20, 32)     # below the horizon (the eye is 0.4 above the floor)
    assert np.all(one[floor_rows] == 0)
    assert np.all(one >= 0) and np.all(one <= 2 + 1e-6)
    assert np.isclose(one.max(), 2.0, rtol=1e-6)                  # the disc, seen from below, at its radiance
    assert np.all(two[floor_rows].mean(axis=2) > 0.01)
    lamp = one.mean(axis=2) > 1.99
    assert lamp.sum() > 10
    assert np.allclose(two[lamp], 2.0, rtol=1e-6)                 # the emitter's own pixels do not change


# ---------------------------------------------------------------- determinism

DETERMINISM = """
root = gr.node('root')
floor = gr.rectangle('floor')
floor:scale(6, 1, 6)
floor:set_material(gr.material{kd = {0.8, 0.7, 0.6}})
root:add_child(floor)
ball = gr.sphere('ball')
ball:translate(0, 1, 0)
ball:set_material(gr.material{kd = {0, 0, 0}, transmit = {1, 1, 1}, ior = 1.5})
root:add_child(ball)
rough = gr.sphere('rough')
rough:scale(0.5, 0.5, 0.5)
rough:translate(1.6, 0.5, 0.3)
rough:set_material(gr.material{kd = {0.2, 0.3, 0.6}, ks = {0.4, 0.4, 0.4}, shininess = 30, reflect = {0.3, 0.3, 0.3}, roughness = 0.4})
root:add_child(rough)
lamp = gr.sphere('lamp')
lamp:scale(0.3, 0.3, 0.3)
lamp:translate(-2.5, 4, -1)
lamp:set_material(gr.material{kd = {0, 0, 0}, emission = {60, 55, 45}})
root:add_child(lamp)
gr.render(root, 'o.png', 40, 30, {0, 5, 7}, {0, -4.2, -7}, {0, 1, 0}, 40, {0, 0, 0},
  {gr.light({2, 3, 2}, {0.3, 0.3, 0.3}, {1, 0, 0})},
  {integrator = 'INTEGRATOR', spp = 8, max_depth = 8, photons = 20000, photon_k = 20, background = 0.1})
"""


@pytest.mark.parametrize("integrator", ["path", "photon"])
def test_same_image_at_one_and_two_threads(write, integrator):
    lua = DETERMINISM.replace("INTEGRATOR", integrator)
    one = render(write, lua, threads=1)
    two = render(write, lua, threads=2)
    assert np.array_equal(one, two)
    assert one.max() > 0.05
    assert not np.array_equal(one, render(write, lua, threads=2, seed=5))   # the seed does change it


# ---------------------------------------------------------------- environment lighting

def write_environment(path, rgb):
    from raytracer.imageio.write import write_image
    write_image(path, np.asarray(rgb, np.float32))


def environment_lookup_numpy(img, d):
    """The lat-long convention of ext/lights/environment.h (row 0 the zenith, u = 0.5 +
    atan2(x, -z) / 2 pi), bilinear, wrapping in longitude and clamping at the poles."""
    h, w = img.shape[:2]
    u = 0.5 + np.arctan2(d[:, 0], -d[:, 2]) / (2 * math.pi)
    v = np.arccos(np.clip(d[:, 1], -1, 1)) / math.pi
    x, y = u * w - 0.5, v * h - 0.5
    x0, y0 = np.floor(x).astype(int), np.floor(y).astype(int)
    fx, fy = x - x0, y - y0
    out = np.zeros((len(d), 3))
    for j in (0, 1):
        yy = np.clip(y0 + j, 0, h - 1)
        wy = fy if j else 1 - fy
        for i in (0, 1):
            xx = (x0 + i) % w
            out += img[yy, xx] * (wy * (fx if i else 1 - fx))[:, None]
    return out


def test_furnace_in_a_constant_environment_image(write, tmp_path):
    """The environment's importance sampling and its MIS with the BSDF: a constant image is a
    uniform background, so an albedo-1 sphere is again invisible."""
    write_environment(tmp_path / "grey.exr", np.full((32, 64, 3), 0.5))
    lua = FURNACE.replace("MATERIAL", "{kd = {1, 1, 1}}").replace("SPP", "64").replace(
        "background = 0.5", "background = 'grey.exr'")
    job = load(write("s.lua", lua))[0]
    a = render_job(job, RenderSettings(seed=1)).image.astype(np.float64)
    b = render_job(job, RenderSettings(seed=2)).image.astype(np.float64)
    h = a.shape[0]
    ys, xs = np.mgrid[0:h, 0:h] + 0.5
    ring = (np.hypot(xs - h / 2, ys - h / 2) / 2).astype(int)
    diff = (a - b).mean(axis=2)
    sigma = np.sqrt(np.bincount(ring.ravel(), weights=(diff ** 2).ravel()) / np.bincount(ring.ravel()) / 2)[ring]
    assert np.all(np.abs(a - 0.5) <= 6 * np.maximum(sigma, 0.5 / 64)[..., None] + 1e-6)
    assert abs(a.mean() - 0.5) < 0.003


def test_lambertian_floor_under_a_varying_environment(write, tmp_path):
    """A floor (kd 0.5) lit only by an environment with a bright band 30 degrees from the
    zenith whose brightness also varies with longitude: L_o = kd / pi * E, E the integral
    of the image's radiance times cos(theta) over the upper hemisphere (numpy quadrature of
    the same lat-long lookup)."""
    h, w = 64, 128
    y = np.arange(h) + 0.5
    x = np.arange(w) + 0.5
    band = 0.05 + 6.0 * np.exp(-((y - h / 6) / 2.5) ** 2)
    img = band[:, None, None] * (1 + 0.9 * np.cos(2 * math.pi * x / w))[None, :, None] * np.array([1.0, 0.8, 0.6])
    write_environment(tmp_path / "band.exr", img)
    lua = (FLOOR.replace("KD", "0.5") +
           CAMERA.replace("EYE", "0.02").replace("SPP", "512").replace("DEPTH", "2").replace("LIGHTS", "{}")
           .replace("background = 0", "background = 'band.exr'"))
    image = render(write, lua)
    # E over the upper hemisphere: Gauss-Legendre in theta on panels between row centres
    # (where the bilinear lookup has its kinks), the trapezoid rule in phi.
    gx, gw = np.polynomial.legendre.leggauss(6)
    edges = np.concatenate([[0.0], (np.arange(h // 2) + 0.5) * math.pi / h, [math.pi / 2]])
    half, mid = np.diff(edges) / 2, (edges[1:] + edges[:-1]) / 2
    theta = (mid[:, None] + half[:, None] * gx).ravel()
    wt = (half[:, None] * gw).ravel()
    phi = (np.arange(4 * w) + 0.5) * 2 * math.pi / (4 * w)
    T, P = np.meshgrid(theta, phi, indexing="ij")
    d = np.stack([np.sin(T) * np.cos(P), np.cos(T), np.sin(T) * np.sin(P)], axis=-1).reshape(-1, 3)
    weights = (wt[:, None] * np.sin(T) * np.cos(T) * (2 * math.pi / (4 * w))).ravel()
    E = (environment_lookup_numpy(img, d) * weights[:, None]).sum(axis=0)
    expected = 0.5 / math.pi * E
    mean = image.reshape(-1, 3).mean(axis=0)
    se = image.reshape(-1, 3).std(axis=0) / math.sqrt(image.shape[0] * image.shape[1])
    assert np.all(np.abs(mean - expected) < 4 * se + 3e-4 * expected), (mean, se, expected)
    assert np.all(se < 0.01 * expected)
