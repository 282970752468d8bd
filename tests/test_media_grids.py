"""Heterogeneous media and Whitted's media (issue 17 items 3, 4 and 7): density grids
(raytracer/scene/grids.py, ext/media/grid.h), their estimators (ext/media/tracking.h: delta
and ratio tracking, the marched optical depth), Whitted's absorption along shadow rays and
its single scattering by ray marching (ext/integrators/whitted.cpp).

Expected values are closed forms (Beer-Lambert through a slab, exp(-integral) through a
linear ramp, the trilinear integral of a grid computed here by numpy) or a numerically
integrated single-scattering integral; stochastic estimates are compared within 4.5
standard errors."""
from __future__ import annotations

import gzip
import math

import numpy as np
import pytest
from test_media import SLAB, render, within_noise

from raytracer import _core
from raytracer.api import load
from raytracer.errors import SceneError
from raytracer.scene import grids

T = _core.testing


def trilinear_integral(grid: np.ndarray, lo, hi, o, d, t1, n=200_000) -> float:
    """The integral of the grid's trilinear density along o + t d over [0, t1], by the
    midpoint rule at n points (the grid (nz, ny, nx) on the nodes of the box lo, hi)."""
    nz, ny, nx = grid.shape
    t = (np.arange(n) + 0.5) * (t1 / n)
    p = np.asarray(o)[None] + t[:, None] * np.asarray(d)[None]
    u = (p - np.asarray(lo)) / (np.asarray(hi) - np.asarray(lo))
    inside = np.all((u >= 0) & (u <= 1), axis=1)
    dims = (nx, ny, nz)
    idx, frac = [], []
    for a in range(3):
        g = np.clip(u[:, a], 0, 1) * (dims[a] - 1)
        i = np.minimum(np.floor(g).astype(int), max(dims[a] - 2, 0))
        idx.append(i)
        frac.append(g - i if dims[a] > 1 else np.zeros_like(g))
    val = np.zeros(n)
    for cx in (0, 1):
        for cy in (0, 1):
            for cz in (0, 1):
                w = ((frac[0] if cx else 1 - frac[0]) * (frac[1] if cy else 1 - frac[1])
                     * (frac[2] if cz else 1 - frac[2]))
                ix = np.minimum(idx[0] + cx, nx - 1)
                iy = np.minimum(idx[1] + cy, ny - 1)
                iz = np.minimum(idx[2] + cz, nz - 1)
                val += w * grid[iz, iy, ix]
    return float((val * inside).sum() * (t1 / n))


def mean_within(got, want, se, k=4.5):
    assert np.all(np.abs(np.asarray(got) - np.asarray(want)) <= k * np.asarray(se) + 1e-9), (got, want, se)


# --- the estimators, along one ray -------------------------------------------------------

def test_a_constant_grid_is_the_homogeneous_slab():
    # Density 1 in the unit cube, a ray along x through it: T = exp(-sigma_t), and delta
    # tracking scatters with total weight int_0^1 sigma_s exp(-sigma_t t) dt.
    g = np.ones((2, 2, 2), np.float32)
    sa, ss = np.array([0.5, 1.0, 2.0]), np.array([1.0, 0.5, 0.2])
    st = sa + ss
    n = 40_000
    marched, ratio, passed, scattered = T.track(g, [0, 0, 0], [1, 1, 1], sa, ss, [-1, 0.5, 0.5], [1, 0, 0], 3.0, n)
    want = np.exp(-st)
    assert np.allclose(marched, want, rtol=1e-12)
    # Ratio tracking: (1 - sigma_t / mu)^N, N Poisson of mean mu = max sigma_t (the majorant),
    # whose second moment is exp(-mu (1 - (1 - sigma_t / mu)^2)).
    mu = st.max()
    second = np.exp(-mu * (1 - (1 - st / mu) ** 2))
    mean_within(ratio, want, np.sqrt((second - want ** 2) / n))
    # Passing is a Bernoulli trial of probability exp(-max sigma_t) with weight T / it.
    p = math.exp(-st.max())
    mean_within(passed, want, want / p * math.sqrt(p * (1 - p) / n))
    mean_within(scattered, ss / st * (1 - np.exp(-st)), np.full(3, 2.0 / math.sqrt(n)))


@pytest.mark.parametrize("sigma_a, sigma_s", [((0.8, 0.8, 0.8), (0.0, 0.0, 0.0)), ((0.3, 1.0, 2.5), (1.0, 0.4, 0.1))],
                         ids=["grey-absorbing", "coloured"])
def test_a_linear_ramp_is_exp_of_minus_its_integral(sigma_a, sigma_s):
    # Density 0 at x = 0 rising to 2 at x = 1 (two nodes): the optical depth through the box
    # along x is sigma_t * 1, whatever y and z.
    g = np.array([[[0.0, 2.0]]], np.float32)            # (nz, ny, nx) = (1, 1, 2)
    st = np.add(sigma_a, sigma_s)
    want = np.exp(-st)
    n = 40_000
    marched, ratio, passed, scattered = T.track(g, [0, 0, 0], [1, 1, 1], sigma_a, sigma_s, [-0.5, 0.3, 0.7],
                                                [1, 0, 0], 2.0, n, 7)
    assert np.allclose(marched, want, rtol=1e-9)        # the midpoint rule is exact for a linear density
    mean_within(ratio, want, np.full(3, 1.0 / math.sqrt(n)))
    mean_within(passed, want, np.full(3, 3.0 / math.sqrt(n)))
    # Scattered weight: int_0^1 2 s sigma_s exp(-sigma_t s^2) ds = sigma_s / sigma_t (1 - exp(-sigma_t)).
    with np.errstate(invalid="ignore", divide="ignore"):
        ws = np.where(np.asarray(sigma_s) > 0, np.asarray(sigma_s) / st * (1 - want), 0.0)
    mean_within(scattered, ws, np.full(3, 3.0 / math.sqrt(n)))


def test_ratio_tracking_is_unbiased_through_a_random_grid():
    rng = np.random.default_rng(3)
    g = rng.uniform(0, 3, size=(5, 7, 9)).astype(np.float32)
    lo, hi = [-1.0, 0.0, 2.0], [1.0, 1.5, 3.0]
    o = np.array([-1.5, 0.2, 1.8])
    d = np.array([1.0, 0.5, 0.4]) / np.linalg.norm([1.0, 0.5, 0.4])
    sa, ss = [0.6, 1.2, 0.3], [0.4, 0.3, 1.5]
    t1 = 4.0
    tau = trilinear_integral(g, lo, hi, o, d, t1)
    assert tau > 0.5
    want = np.exp(-np.add(sa, ss) * tau)
    n = 40_000
    marched, ratio, passed, _ = T.track(g, lo, hi, sa, ss, o, d, t1, n, 11)
    # The midpoint rule at two steps a sample spacing, on a rough trilinear field: its
    # optical depth within 0.2%.
    assert np.allclose(-np.log(marched) / np.add(sa, ss), tau, rtol=2e-3)
    mean_within(ratio, want, np.full(3, 0.8 / math.sqrt(n)))
    mean_within(passed, want, np.full(3, 2.0 / math.sqrt(n)))


def test_a_ray_that_misses_the_box_is_not_dimmed():
    g = np.full((3, 3, 3), 5.0, np.float32)
    out = T.track(g, [0, 0, 0], [1, 1, 1], [1, 1, 1], [1, 1, 1], [-1, 2, 0.5], [1, 0, 0], 5.0, 100)
    for v in out[:3]:
        assert np.allclose(v, 1)
    assert np.allclose(out[3], 0)


# --- rendered: grids in solids -------------------------------------------------------------

def test_a_density_ramp_in_a_slab_renders_as_beer_lambert(write):
    # The slab's box spans z in [-d/2, d/2]; a grid of two nodes along z, 0 and 2, has
    # the optical depth of density 1 through it: exp(-sigma d), as for the homogeneous slab.
    d, sigma = 1.3, (0.3, 1.0, 2.5)
    want = np.exp(-np.array(sigma) * d)
    medium = "sigma_a = {{{:g}, {:g}, {:g}}}, density = {{1, 1, 2, 0, 2}}".format(*sigma)
    img = render(write, SLAB.format(d=d, medium=medium, integrator="path", spp=64))
    within_noise(img, want)
    whitted = render(write, SLAB.format(d=d, medium=medium, integrator="whitted", spp=1), name="w.lua")
    assert np.allclose(whitted, want, rtol=5e-4)


def test_whitted_shadow_rays_are_dimmed_by_fog(write):
    # A floor seen straight down (orthographic) through absorbing fog, lit by a point light
    # at height h above it: the centre's light travels h to the floor and H back up to
    # the camera, so fog multiplies it by exp(-sigma (h + H)).
    lua = """
    local root = gr.node('root')
    local floor = gr.rectangle('floor')
    floor:scale(10, 1, 10)
    floor:set_material(gr.material{{kd = {{0.8, 0.8, 0.8}}}})
    root:add_child(floor)
    gr.render(root, 'f.png', 8, 8, {{0, 4, 0}}, {{0, -1, 0}}, {{0, 0, -1}}, 10, {{0, 0, 0}},
              {{gr.light({{0, 2, 0}}, {{5, 5, 5}}, {{1, 0, 0}})}},
              {{integrator = 'whitted', lens = {{type = 'ortho', focal_distance = 4}}{fog}}})
    """
    clear = render(write, lua.format(fog=""))
    foggy = render(write, lua.format(fog=", medium = gr.medium{sigma_a = {0.1, 0.2, 0.4}}"), name="f.lua")
    c = (slice(3, 5), slice(3, 5))
    assert clear[c].min() > 0.1
    ratio = foggy[c].mean(axis=(0, 1)) / clear[c].mean(axis=(0, 1))
    assert np.allclose(ratio, np.exp(-np.array([0.1, 0.2, 0.4]) * (2 + 4)), rtol=2e-3)


def single_scattering(sa, ss, g, light, intensity, length, n=400_001) -> float:
    """The single-scattering radiance along the camera ray (0, 0, 5) - t z, t in [0,
    length], of a point light (no falloff) in homogeneous fog, by Simpson's rule. The
    light's intensity is pi x its colour, as rt's path tracer takes it (a white Lambertian
    surface facing it shows the colour)."""
    st = sa + ss
    t = np.linspace(0.0, length, n)
    x = np.stack([np.zeros_like(t), np.zeros_like(t), 5 - t], axis=1)
    to = np.asarray(light)[None] - x
    r = np.linalg.norm(to, axis=1)
    cos = -to[:, 2] / r                                  # the ray travels -z
    phase = (1 - g * g) / (4 * math.pi * (1 + g * g - 2 * g * cos) ** 1.5)
    f = np.exp(-st * t) * ss * phase * (math.pi * intensity) * np.exp(-st * r)
    h = length / (n - 1)
    return float(h / 3 * (f[0] + f[-1] + 4 * f[1:-1:2].sum() + 2 * f[2:-1:2].sum()))


def test_whitted_single_scattering_matches_the_integral(write):
    # Fog in front of a black wall 10 away, a point light off the camera's axis: the pixel
    # is the light the fog scatters into the ray, integrated numerically here.
    sa, ss, g, intensity = 0.05, 0.2, 0.3, 4.0
    lua = f"""
    local root = gr.node('root')
    local wall = gr.rectangle('wall')
    wall:rotate('x', 90)
    wall:scale(50, 50, 1)
    wall:translate(0, 0, -5)
    wall:set_material(gr.material{{kd = {{0, 0, 0}}, ks = {{0, 0, 0}}}})
    root:add_child(wall)
    gr.render(root, 'f.png', 4, 4, {{0, 0, 5}}, {{0, 0, -1}}, {{0, 1, 0}}, 0.05, {{0, 0, 0}},
              {{gr.light({{1, 0.5, 1}}, {{{intensity}, {intensity}, {intensity}}}, {{1, 0, 0}})}},
              {{integrator = 'whitted', spp = 16, background = {{1, 1, 1}},
                medium = gr.medium{{sigma_a = {sa}, sigma_s = {ss}, g = {g}}}}})
    """
    img = render(write, lua)
    want = single_scattering(sa, ss, g, (1, 0.5, 1), intensity, 10.0)
    assert want > 0.01
    assert np.allclose(img.reshape(-1, 3).mean(axis=0), want, rtol=0.01)
    assert img.std() < 0.05 * want                       # deterministic marching, jittered: little noise


BALL = """
root = gr.node('root')
ball = gr.nh_sphere('ball', {{0, 0, 0}}, 1)
ball:set_material(gr.material{{kd = {{0, 0, 0}}, ks = {{0, 0, 0}}, transmit = 1, ior = 1}})
ball:set_medium(gr.medium{{sigma_a = {{0.5, 0.2, 0.05}}, sigma_s = {{0.2, 0.5, 1.0}}, g = 0.3{density}}})
root:add_child(ball)
{lamp}
gr.render(root, 'x.png', 24, 24, {{0, 0, 4}}, {{0, 0, -1}}, {{0, 1, 0}}, 35, {{0, 0, 0}}, {lights},
          {{integrator = '{integrator}', spp = {spp}, max_depth = 2, background = {{0, 0, 0}}}})
"""
POINT = ("", "{gr.light({2, 2, 2}, {10, 10, 10}, {1, 0, 0})}")
AREA = ("local lamp = gr.nh_sphere('lamp', {2, 2, 2}, 0.3)\n"
        "lamp:set_material(gr.material{kd = {0, 0, 0}, emission = {300, 300, 300}, light_samples = 4})\n"
        "root:add_child(lamp)", "{}")


@pytest.mark.parametrize("light", [POINT, AREA], ids=["point-light", "area-light"])
@pytest.mark.parametrize("density", ["", ", density = {2, 2, 2, 0, 1, 2, 1, 0.5, 2, 1.5, 0}"],
                         ids=["homogeneous", "grid"])
def test_whitted_single_scattering_is_the_path_tracers(write, light, density):
    # A ball of thin medium behind an invisible boundary, lit from the side: the path
    # tracer at max_depth 2 (a medium vertex and its light sample, nothing more) computes
    # exactly the single scattering Whitted ray marches; the two agree within the path
    # tracer's noise (and the marching's 1%).
    lamp, lights = light
    def go(integrator, spp, name):
        return render(write, BALL.format(density=density, lamp=lamp, lights=lights, integrator=integrator, spp=spp),
                      name=name)
    whitted = go("whitted", 4, "w.lua")
    path = go("path", 256, "p.lua")
    assert whitted.mean() > 0.01
    px = path.reshape(-1, 3)
    se = px.std(axis=0) / math.sqrt(len(px))
    got = whitted.reshape(-1, 3).mean(axis=0)
    assert np.all(np.abs(got - px.mean(axis=0)) <= 4.5 * se + 0.01 * got), (got, px.mean(axis=0), se)


def test_whitted_light_shafts_are_shadowed(write):
    # A blocker between the light and part of the ray removes the light scattered there.
    base = """
    local root = gr.node('root')
    local wall = gr.rectangle('wall')
    wall:rotate('x', 90)
    wall:scale(50, 50, 1)
    wall:translate(0, 0, -5)
    wall:set_material(gr.material{kd = {0, 0, 0}, ks = {0, 0, 0}})
    root:add_child(wall)
    %s
    gr.render(root, 'f.png', 4, 4, {0, 0, 5}, {0, 0, -1}, {0, 1, 0}, 0.05, {0, 0, 0},
              {gr.light({2, 0, 0}, {4, 4, 4}, {1, 0, 0})},
              {integrator = 'whitted', spp = 4, medium = gr.medium{sigma_s = 0.2}})
    """
    blocker = """local b = gr.cube('b'); b:scale(0.2, 3, 3); b:translate(1, -1.5, -1.5); root:add_child(b)"""
    open_ = render(write, base % "")
    shaded = render(write, base % blocker, name="b.lua")
    assert 0 < shaded.mean() < 0.8 * open_.mean()


# --- readers -------------------------------------------------------------------------------

def test_readers_agree_on_the_order_of_a_grid(tmp_path):
    rng = np.random.default_rng(1)
    xyz = rng.uniform(0, 1, size=(4, 3, 2))                # a[x, y, z]
    np.save(tmp_path / "g.npy", xyz)
    want = np.transpose(xyz, (2, 1, 0)).astype(np.float32)  # (nz, ny, nx)
    assert np.array_equal(grids.read_npy(tmp_path / "g.npy", "density"), want)
    for gz in (False, True):
        grids.write_nrrd(tmp_path / "g.nrrd", want, gzip_data=gz)
        assert np.array_equal(grids.read_nrrd(tmp_path / "g.nrrd", "density"), want)
    table = [4, 3, 2, *want.ravel().tolist()]            # x fastest
    assert np.allclose(grids.from_table(table, "density"), want)
    # Big-endian bytes and another type, written by hand.
    data = np.arange(8, dtype=">u2").tobytes()
    (tmp_path / "b.nrrd").write_bytes(b"NRRD0005\n# a comment\ntype: ushort\ndimension: 3\nsizes: 2 2 2\n"
                                      b"endian: big\nencoding: gzip\n\n" + gzip.compress(data))
    got = grids.read_nrrd(tmp_path / "b.nrrd", "density")
    assert got[1, 0, 1] == 5 and got[0, 1, 0] == 2


def test_a_table_and_a_file_render_alike(write, tmp_path):
    grid = np.array([[[0.0, 2.0]]], np.float32)
    grids.write_nrrd(tmp_path / "ramp.nrrd", np.transpose(grid, (2, 1, 0)).reshape(2, 1, 1))
    table = render(write, SLAB.format(d=1, medium="sigma_a = 1, density = {1, 1, 2, 0, 2}", integrator="whitted",
                                      spp=1), name="t.lua")
    np.save(tmp_path / "ramp.npy", np.array([0.0, 2.0]).reshape(1, 1, 2))
    for name in ("ramp.nrrd", "ramp.npy"):
        got = render(write, SLAB.format(d=1, medium=f"sigma_a = 1, density = '{name}'", integrator="whitted",
                                        spp=1), name="f.lua")
        assert np.array_equal(got, table), name


BAD_GRIDS = [
    ("density = {2, 2, 2, 1, 2, 3}", "density: 2 x 2 x 2 = 8 values expected, got 3"),
    ("density = {0, 1, 1}", "density: nx must be a whole number >= 1, got 0"),
    ("density = {1, 1, 2, 1, -3}", "density: densities must be finite numbers >= 0, got -3 at x=0, y=0, z=1"),
    ("density = {1, 1, 1, 'a'}", "density: value 1 must be a number, got str"),
    ("density = {nx = 1}", "density: a table {nx, ny, nz, values...} (a list) expected"),
    ("density = 'nothere.npy'", "density: cannot find grid file 'nothere.npy' (looked for "),
    ("density = 'g.txt'", "density: a grid file (.npy, .nrrd, .vdb) expected, got 'g.txt'"),
    ("density = 'bad.npy'", "density: 'bad.npy' is not a readable .npy file"),
    ("density = 'flat.npy'", "density: 'flat.npy': an array of shape (nx, ny, nz) expected, got shape (4, 4)"),
    ("density = 'nan.npy'", "density ('nan.npy'): densities must be finite numbers >= 0, got nan"),
    ("density = 'magic.nrrd'", "density ('magic.nrrd'): not an NRRD file"),
    ("density = 'short.nrrd'", "density ('short.nrrd'): 8 values of 4 bytes expected, got 8 bytes"),
    ("density = 'ascii.nrrd'", "density ('ascii.nrrd'): encoding 'ascii' is not supported (raw or gzip)"),
    ("density = gr.material{}", "density: a number, a table {nx, ny, nz, values...}, a grid file"),
    ("density = gr.texture('t.png')", "density: a procedural texture (gr.noise"),
]


@pytest.mark.parametrize("field, message", BAD_GRIDS, ids=[f for f, _ in BAD_GRIDS])
def test_bad_grids_are_one_line_errors(write, tmp_path, field, message):
    (tmp_path / "g.txt").write_text("1 2 3")
    (tmp_path / "bad.npy").write_bytes(b"not numpy")
    np.save(tmp_path / "flat.npy", np.ones((4, 4)))
    np.save(tmp_path / "nan.npy", np.full((2, 2, 2), np.nan))
    (tmp_path / "magic.nrrd").write_bytes(b"P6\n2 2\n255\n")
    head = "NRRD0004\ntype: float\ndimension: 3\nsizes: 2 2 2\nencoding: {}\n\n"
    (tmp_path / "short.nrrd").write_bytes(head.format("raw").encode() + b"\0" * 8)
    (tmp_path / "ascii.nrrd").write_bytes(head.format("ascii").encode() + b"1 2 3 4 5 6 7 8")
    from PIL import Image
    Image.new("RGB", (2, 2)).save(tmp_path / "t.png")
    p = write("bad.lua", f"local x = 1\ngr.medium{{sigma_a = 1, {field}}}\n")
    with pytest.raises(SceneError) as e:
        load(p)
    text = str(e.value)
    assert message in text and "\n" not in text, text
    assert e.value.line == 2


def test_fog_must_be_homogeneous(write):
    lua = SLAB.format(d=1, medium="sigma_a = 1", integrator="whitted", spp=1).replace(
        "lens = {type = 'ortho'}", "lens = {type = 'ortho'}, medium = gr.medium{density = {1, 1, 1, 2}}")
    with pytest.raises(SceneError, match=r"options.medium: a homogeneous medium expected"):
        load(write("f.lua", lua))


def test_a_procedural_texture_is_a_density(write):
    noise = _core.texture_density(_core.Texture(kind=_core.TextureKind.noise, scale=(4, 4, 4)), 16)
    assert noise.shape == (16, 16, 16) and noise.min() >= 0 and noise.std() > 0.01
    lua = SLAB.format(d=1, medium="sigma_a = 2, density = gr.noise{scale = 4}", integrator="whitted", spp=1)
    img = render(write, lua)
    # Dimmed by somewhere between nothing and the densest the noise gets, and not evenly.
    assert 0 < img.min() < img.max() < 1 and img.std() > 1e-3


# --- determinism ---------------------------------------------------------------------------

SMOKE = """
local root = gr.node('root')
local floor = gr.rectangle('floor')
floor:scale(4, 1, 4)
floor:set_material(gr.material{kd = {0.8, 0.8, 0.8}})
root:add_child(floor)
local box = gr.cube('box')
box:translate(-0.5, 0, -0.5)
box:scale(1.5, 1.5, 1.5)
box:set_material(gr.material{kd = {0, 0, 0}, transmit = 1, ior = 1})
box:set_medium(gr.medium{sigma_a = 0.5, sigma_s = {2, 3, 4}, g = 0.4,
                         density = {2, 3, 2, 0, 1, 2, 3, 1, 0, 3, 2, 1, 1, 0.5, 2}})
root:add_child(box)
gr.render(root, 's.png', 20, 20, {0, 3, 4}, {0, -3, -4}, {0, 1, 0}, 45, {0.1, 0.1, 0.1},
          {gr.light({1, 3, 1}, {6, 6, 6}, {1, 0, 0})},
          {integrator = 'INTEGRATOR', spp = 4, medium = gr.medium{sigma_s = 0.03}})
"""


@pytest.mark.parametrize("integrator", ["path", "whitted"])
def test_grid_renders_are_the_same_at_any_thread_count(write, integrator):
    lua = SMOKE.replace("INTEGRATOR", integrator)
    one = render(write, lua, threads=1)
    two = render(write, lua, threads=2)
    assert np.array_equal(one, two)
    assert np.isfinite(one).all() and one.mean() > 0
