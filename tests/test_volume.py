"""Direct volume rendering (gr.volume: ext/shapes/volume.h, ext/media/volume.h, the driver's
volume_along in ext/integrators/driver.cpp; docs/volumes.md).

The renders are orthographic views straight down -z through a volume whose grid varies only
along the view, so every ray of a pixel meets the same values and a pixel is exactly the
integral along one ray. They are checked against an independent numpy front-to-back
integration: the same quadrature (equal steps, midpoint samples, early termination), which
the render must match to float precision, and the continuous integral (a 200,000-step sum),
which it must approach within the step's error. Closed forms where there are some: a
constant slab sends back c (1 - exp(-alpha L)) and lets through exp(-alpha L) for a model
length L; a shadow ray through it is dimmed by exp(-alpha L) along its own path.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from raytracer.api import load
from raytracer.driver import RenderSettings, render_job
from raytracer.errors import SceneError
from raytracer.scene.grids import write_nrrd

OPAQUE = 1e-3   # kVolumeOpaque in ext/media/volume.h: a ray whose transmittance falls below stops
N = 16          # image side, pixels

VIEW = """
local root = gr.node('root')
local v = gr.volume('v', {grid}, {{transfer = {transfer}{step}}})
v:translate(-0.5, -0.5, -0.5)
{place}
root:add_child(v)
{extra}
gr.render(root, 'v.png', {n}, {n}, {{0, 0, 5}}, {{0, 0, -1}}, {{0, 1, 0}}, 90, {{0, 0, 0}}, {{{lights}}},
          {{integrator = '{integrator}', spp = 1, background = {{1, 1, 1}}, lens = {{type = 'ortho'}}}})
"""
# The cube 4 x 4 x DEPTH about the origin: wider than the view (x, y in [-1, 1]).
DEPTH = 2.0
SLAB = f"v:scale(4, 4, {DEPTH})"
# A surface inside the cube over the view's left half (x < 0), facing the camera, emitting E.
E = (0.2, 0.5, 0.9)
WALL = """
local wall = gr.rectangle('wall')
wall:rotate('x', 90)
wall:scale(1, 2, 1)
wall:translate(-1, 0, {z})
wall:set_material(gr.material{{kd = {{0, 0, 0}}, emission = {{{e}}}}})
root:add_child(wall)
"""


def lua_list(values) -> str:
    return "{" + ", ".join(f"{float(x):.17g}" for x in values) + "}"


def z_grid(values) -> str:
    """A 2 x 2 x nz table grid whose values vary only along z (x fastest)."""
    return lua_list([2, 2, len(values), *[v for v in values for _ in range(4)]])


def transfer_lua(points) -> str:
    return "{" + ", ".join(lua_list(p) for p in points) + "}"


def render(write, integrator="whitted", name="v.lua", threads=0, **fields) -> np.ndarray:
    f = {"grid": "", "transfer": "", "step": "", "place": SLAB, "extra": "", "lights": "",
         "n": N, "integrator": integrator, **fields}
    job = load(write(name, VIEW.format(**f)))[0]
    return render_job(job, RenderSettings(threads=threads)).image.astype(np.float64)


# -- the numpy reference ------------------------------------------------------------------
def transfer_at(points, x):
    """Colour (..., 3) and alpha (...) of the piecewise-linear transfer at values x."""
    p = np.asarray(points, np.float64)
    c = np.stack([np.interp(x, p[:, 0], p[:, k]) for k in (1, 2, 3)], axis=-1)
    return c, np.interp(x, p[:, 0], p[:, 4])


def integrate(values, points, s_end, steps, stop=OPAQUE):
    """Front to back along a ray entering the cube at model z = 1 and going to z = 1 - s_end
    (model length s_end) in `steps` equal steps with midpoint samples, the grid's nodes at
    z = k / (nz - 1) and linear between; stop: the transmittance at which a ray stops (0:
    never). Returns (C, T)."""
    nodes = np.linspace(0, 1, len(values))
    C, T = np.zeros(3), 1.0
    ds = s_end / steps
    z = 1 - (np.arange(steps) + 0.5) * ds
    col, alpha = transfer_at(points, np.interp(z, nodes, values))
    for c, a in zip(col, 1 - np.exp(-alpha * ds)):
        C += T * a * c
        T *= 1 - a
        if T < stop:
            return C, 0.0
    return C, T


# A grid of 9 values along z and a transfer of four points, both chosen to be uneven.
VALUES = [0.05, 0.3, 0.9, 0.55, 0.2, 0.7, 1.0, 0.4, 0.1]
POINTS = [(0.1, 0.0, 0.1, 0.3, 0.2), (0.35, 0.9, 0.4, 0.1, 1.5), (0.6, 0.2, 0.8, 0.3, 0.4),
          (0.95, 1.0, 1.0, 0.9, 3.0)]


@pytest.mark.parametrize("integrator", ["whitted", "path", "photon", "bdpt"])
def test_compositing_matches_numpy_front_to_back(write, integrator):
    """Left half: the volume in front of an emitting wall inside the cube, composited at the
    wall's depth (C + T E); right half: the whole cube in front of the background (C + T)."""
    # Steps that do not divide the lengths: ceil(length / step) is then safe from rounding.
    step, z_wall = 0.045, -0.25   # the wall at model z 0.375: 0.625 of the cube in front of it
    img = render(write, integrator, grid=z_grid(VALUES), transfer=transfer_lua(POINTS), step=f", step = {step}",
                 extra=WALL.format(z=z_wall, e=", ".join(map(str, E))))
    s_wall = 0.5 - z_wall / DEPTH
    c, t = integrate(VALUES, POINTS, s_wall, math.ceil(s_wall / step))
    left = c + t * np.array(E)
    c, t = integrate(VALUES, POINTS, 1.0, math.ceil(1.0 / step))
    right = c + t
    assert 0.05 < t < 0.9   # the volume both shows and lets some light through
    assert np.allclose(img[:, : N // 2 - 1], left, atol=2e-5), (img[0, 0], left)
    assert np.allclose(img[:, N // 2 + 1:], right, atol=2e-5), (img[0, -1], right)


def test_small_steps_approach_the_continuous_integral(write):
    img = render(write, grid=z_grid(VALUES), transfer=transfer_lua(POINTS), step=", step = 0.002")
    c, t = integrate(VALUES, POINTS, 1.0, 200_000, stop=0)
    assert np.allclose(img, c + t, atol=2e-4), (img[0, 0], c + t)


@pytest.mark.parametrize("alpha", [0.3, 2.0])
def test_a_constant_slab_is_the_closed_form(write, alpha):
    """Alpha is per model unit: the cube is 2 world units deep, its model depth 1."""
    colour = np.array([0.9, 0.4, 0.1])
    img = render(write, grid="{1, 1, 1, 0.5}", transfer=transfer_lua([(0, *colour, alpha)]))
    want = colour * (1 - math.exp(-alpha)) + math.exp(-alpha)
    assert np.allclose(img, want, atol=1e-6), (img[0, 0], want)


@pytest.mark.parametrize("value", [-1.0, 0.2, 0.35, 0.5, 0.8, 2.0])
def test_transfer_is_piecewise_linear_and_constant_beyond_its_ends(write, value):
    points = [(0.2, 1.0, 0.0, 0.0, 0.5), (0.5, 0.0, 1.0, 0.0, 2.0), (0.8, 0.0, 0.0, 1.0, 1.0)]
    # By hand: between points i and i + 1 at fraction f, (1 - f) p_i + f p_{i+1}; the first
    # point's below it and the last point's above it.
    if value <= 0.2:
        c, alpha = np.array([1.0, 0, 0]), 0.5
    elif value >= 0.8:
        c, alpha = np.array([0, 0, 1.0]), 1.0
    elif value <= 0.5:
        f = (value - 0.2) / 0.3
        c, alpha = np.array([1 - f, f, 0]), 0.5 + 1.5 * f
    else:
        f = (value - 0.5) / 0.3
        c, alpha = np.array([0, 1 - f, f]), 2.0 - f
    img = render(write, grid=f"{{1, 1, 1, {value}}}", transfer=transfer_lua(points))
    want = c * (1 - math.exp(-alpha)) + math.exp(-alpha)
    assert np.allclose(img, want, atol=1e-6), (img[0, 0], want)


def test_early_termination_changes_nothing_beyond_its_threshold(write):
    """A dense volume stops the rays well inside it: the render differs from the full
    integral (no termination) by at most the threshold times the brightest that the rest
    could add (the colours and the background are at most 1)."""
    points = [(0.0, 1.0, 0.2, 0.1, 4.0), (1.0, 0.1, 0.6, 1.0, 12.0)]
    values = [0.0, 1.0, 0.3, 0.8, 0.5]
    img = render(write, grid=z_grid(values), transfer=transfer_lua(points), step=", step = 0.0097")
    stopped = integrate(values, points, 1.0, 104)
    full = integrate(values, points, 1.0, 104, stop=0)
    assert stopped[1] == 0 and 0 < full[1] < OPAQUE   # it did stop early
    assert np.allclose(img, stopped[0], atol=2e-5)
    assert np.all(np.abs(img - (full[0] + full[1])) <= OPAQUE)


def test_node_transforms_place_the_cube(write):
    """The grid varies along model x; turned about y by 90 degrees model x runs along -z
    (away from the camera), so the ray meets the values from the first to the last. The cube is
    scaled to 1 x 1 x 2 and moved right by 0.5: it covers x in [0, 1], y in [-0.5, 0.5] of
    the view (which spans [-1, 1]^2), and the background shows everywhere else."""
    grid = lua_list([len(VALUES), 1, 1, *VALUES])
    place = "v:scale(2, 1, 1)\nv:rotate('y', 90)\nv:translate(0.5, 0, 0)"
    img = render(write, grid=grid, transfer=transfer_lua(POINTS), step=", step = 0.048", place=place, n=32)
    c, t = integrate(VALUES[::-1], POINTS, 1.0, 21)
    # Pixel centres at x = (i + 0.5) / 16 - 1, y = 1 - (j + 0.5) / 16: inside the cube for
    # columns 16..31 and rows 8..23; three pixels from its edges (which the filter blends).
    assert np.allclose(img[11:21, 19:29], c + t, atol=2e-5), (img[16, 20], c + t)
    reversed_order = integrate(VALUES, POINTS, 1.0, 21)
    assert not np.allclose(c + t, reversed_order[0] + reversed_order[1], atol=1e-2)   # the order shows
    outside = np.ones((32, 32), bool)
    outside[5:27, 13:] = False
    assert np.all(img[outside] == 1.0)


def test_volumes_dim_shadow_rays(write):
    """A lit diffuse floor at z = -1.5 behind a clear slab (colour 0, alpha 1.5, model depth 1
    between z = -1 and 1) is dimmed twice: along the camera ray by exp(-1.5), and along the
    shadow ray to the light by exp(-1.5 L), L the shadow ray's model length through the slab."""
    floor = """
local floor = gr.rectangle('floor')
floor:rotate('x', 90)
floor:scale(3, 3, 1)
floor:translate(0, 0, -1.5)
floor:set_material(gr.material({1, 1, 1}, {0, 0, 0}, 1))
root:add_child(floor)
"""
    light = "gr.light({0.6, 0.3, 4}, {1, 1, 1}, {1, 0, 0})"
    kw = {"transfer": transfer_lua([(0, 0, 0, 0, 1.5)]), "extra": floor, "lights": light}
    lit = render(write, grid="{1, 1, 1, 0.5}", **kw)
    bare = render(write, name="bare.lua", grid="{1, 1, 1, 0.5}", **{**kw, "transfer": transfer_lua([(0, 0, 0, 0, 0)])})
    x = (np.arange(N) + 0.5) / (N / 2) - 1
    px, py = np.meshgrid(x, -x)            # row 0 at the top (y = +1)
    d = np.stack([0.6 - px, 0.3 - py, np.full_like(px, 5.5)], axis=-1)   # floor to light
    inside = d * (DEPTH / 5.5)                     # its stretch through the slab, DEPTH of z
    model = np.linalg.norm(inside / np.array([4.0, 4.0, DEPTH]), axis=-1)   # in model units
    shadow = np.exp(-1.5 * model)
    want = bare * (math.exp(-1.5) * shadow)[..., None]
    inner = (slice(1, -1), slice(1, -1))
    assert np.allclose(lit[inner], want[inner], rtol=2e-4), (lit[8, 8], want[8, 8])


def test_grid_files_and_tables_agree(write, tmp_path):
    """The same grid as a table (x fastest), an .npy array a[x, y, z] and an NRRD file."""
    rng = np.random.default_rng(7)
    g = rng.random((3, 4, 5))          # (nz, ny, nx)
    np.save(tmp_path / "g.npy", np.transpose(g, (2, 1, 0)))
    write_nrrd(tmp_path / "g.nrrd", g.astype(np.float32))
    table = lua_list([5, 4, 3, *g.astype(np.float32).ravel()])
    place = "v:scale(2, 2, 2)\nv:rotate('x', 30)\nv:rotate('y', 20)"
    kw = {"transfer": transfer_lua(POINTS), "place": place}
    images = [render(write, name=f"{i}.lua", grid=grid, **kw)
              for i, grid in enumerate([table, "'g.npy'", "'g.nrrd'"])]
    assert images[0].std() > 0.01
    assert np.array_equal(images[0], images[1]) and np.array_equal(images[0], images[2])


@pytest.mark.parametrize("integrator", ["whitted", "path"])
def test_same_bits_at_one_and_two_threads(write, integrator):
    grid = "'" + str(__import__("pathlib").Path(__file__).parents[1] / "scenes/volumes/phantom.nrrd") + "'"
    transfer = transfer_lua([(0.1, 0, 0, 0, 0), (0.2, 0.9, 0.5, 0.5, 2), (0.6, 1, 0.9, 0.2, 40), (1, 1, 1, 1, 80)])
    place = "v:scale(1.5, 1.5, 1.5)\nv:rotate('y', 30)"
    kw = {"grid": grid, "transfer": transfer, "place": place, "n": 24, "integrator": integrator,
          "extra": WALL.format(z=0, e="0.3, 0.3, 0.3"), "lights": "gr.light({1, 2, 4}, {1, 1, 1}, {1, 0, 0})"}
    one = render(write, threads=1, **kw)
    two = render(write, threads=2, **kw)
    assert one.std() > 0.01 and np.array_equal(one, two)


BAD = [
    ("'missing.npy'", "{{0, 1, 1, 1, 1}}", "", "argument 2 (grid): cannot find grid file 'missing.npy'"),
    ("'g.vdb'", "{{0, 1, 1, 1, 1}}", "", "argument 2 (grid) ('g.vdb'): not an OpenVDB file (no VDB magic number)"),
    ("'flat.npy'", "{{0, 1, 1, 1, 1}}", "", "an array of shape (nx, ny, nz) expected, got shape (3, 4)"),
    ("{2, 2, 2, 1, 2, 3}", "{{0, 1, 1, 1, 1}}", "", "2 x 2 x 2 = 8 values expected, got 3"),
    ("{2, 0, 2}", "{{0, 1, 1, 1, 1}}", "", "ny must be a whole number >= 1, got 0"),
    ("{1, 1, 1, 0}", "{{0, 1, 1, 1, 1}, {0.5, 1, 1, 1, 1}, {0.4, 1, 1, 1, 1}}", "",
     "options.transfer[3]: values in ascending order expected, got 0.5 then 0.4"),
    ("{1, 1, 1, 0}", "{{0, 1, 1, 1}}", "", "options.transfer[1] {value, r, g, b, alpha}: 5-tuple expected"),
    ("{1, 1, 1, 0}", "{{0, 1, 1, 1, -2}}", "", "options.transfer[1]: alpha (5th number, per unit length) >= 0"),
    ("{1, 1, 1, 0}", "{}", "", "options.transfer: a non-empty list of {value, r, g, b, alpha} expected"),
    ("{1, 1, 1, 0}", "{{0, 1, 1, 1, 1}}", ", step = 0", "options.step: a number from 0.0001 to 1 (model units)"),
    ("{1, 1, 1, 0}", "{{0, 1, 1, 1, 1}}", ", step = 'fine'", "options.step: number expected, got the string 'fine'"),
]


@pytest.mark.parametrize("grid, transfer, step, message", BAD)
def test_bad_input_is_one_line_at_the_call(write, tmp_path, grid, transfer, step, message):
    np.save(tmp_path / "flat.npy", np.zeros((3, 4)))
    (tmp_path / "g.vdb").write_bytes(b"")
    lua = f"local v = gr.volume('v', {grid}, {{transfer = {transfer}{step}}})\n"
    with pytest.raises(SceneError) as e:
        load(write("bad.lua", "-- a bad volume\n" + lua))
    assert e.value.line == 2 and message in str(e.value) and "\n" not in str(e.value), str(e.value)
    assert str(e.value).startswith(f"{tmp_path / 'bad.lua'}:2: gr.volume: ")


def test_no_options_and_not_a_csg_operand(write):
    with pytest.raises(SceneError, match=r"gr.volume: argument 3 \(options\): a table"):
        load(write("a.lua", "gr.volume('v', {1, 1, 1, 0})\n"))
    lua = ("local v = gr.volume('v', {1, 1, 1, 0}, {transfer = {{0, 1, 1, 1, 1}}})\n"
           "local u = gr.union('u', v, gr.sphere('s'))\n")
    with pytest.raises(SceneError):
        load(write("b.lua", lua))


def test_bad_grid_from_the_command_line_is_one_line_and_exit_2(write):
    import subprocess
    import sys
    path = write("cli.lua", "local v = gr.volume('v', {2, 2, 2, 1}, {transfer = {{0, 1, 1, 1, 1}}})\n")
    run = subprocess.run([sys.executable, "-m", "raytracer", str(path)], capture_output=True, text=True)
    assert run.returncode == 2
    assert run.stderr.strip() == f"{path}:1: gr.volume: argument 2 (grid): 2 x 2 x 2 = 8 values expected, got 1"


@pytest.mark.parametrize("integrator", ["whitted", "path"])
def test_explain_shows_the_volume_term_and_the_terms_sum(write, integrator):
    """rt explain's terms (TermKind.volume among them) sum to the pixel the render made."""
    import raytracer
    from raytracer import api
    from raytracer.explain import text
    lua = VIEW.format(grid=z_grid(VALUES), transfer=transfer_lua(POINTS), step="", place=SLAB,
                      extra=WALL.format(z=-0.25, e="0.2, 0.5, 0.9"), lights="", n=N, integrator=integrator)
    loaded = raytracer.load(write("x.lua", lua))
    image = raytracer.render(loaded, integrator=integrator, spp=1)
    for x in (2, N - 3):
        t = api.explain(loaded, x, 5, integrator=integrator, spp=1)
        (s,) = t["samples"]
        assert s["terms_sum"] == pytest.approx(s["radiance"], rel=1e-9, abs=1e-12)
        assert image[5, x] == pytest.approx(s["radiance"], rel=1e-6, abs=1e-7)
        assert "volume" in text(t)
