"""Non-photorealistic rendering (the render option npr, raytracer/npr/, ext/shading/phong.h
toon): outline positions and widths against the projected geometry (a sphere's outline
circle, a cube's edges, computed here with numpy), the toon bands' levels, the hatching's
ink against the darkness it renders, the painterly strokes' determinism, and the one-line
errors of bad npr options."""
from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pytest

import raytracer
from raytracer.errors import SceneError
from raytracer.npr import hatching, lines

W = H = 96
FOVY = 40.0
F = (H / 2) / math.tan(math.radians(FOVY / 2))   # pixels per unit at unit distance (pinhole)

# White surfaces lit only by the ambient light (kd * ambient = 1), on white: only the lines,
# drawn in red, change the image, and 1 - green is their coverage.
WHITE = "m = gr.material({1, 1, 1}, {0, 0, 0}, 1)\n"


def script(body: str, npr: str, extra: str = "", size=(W, H), lights="{}", ambient="{1, 1, 1}",
           background="{1, 1, 1}") -> str:
    return (f"root = gr.node('root')\n{WHITE}{body}\n"
            f"gr.render(root, 'o.png', {size[0]}, {size[1]}, {{0, 0, 0}}, {{0, 0, -1}}, {{0, 1, 0}}, {FOVY}, "
            f"{ambient}, {lights}, {{background = {background}, npr = {npr}{extra}}})\n")


def render(write, text: str, name="s.lua", **kw) -> np.ndarray:
    return raytracer.render(write(name, text), **kw)


SPHERE = "s = gr.nh_sphere('s', {0, 0, -5}, 1)\ns:set_material(m)\nroot:add_child(s)"
RED_LINES = "{shading = 'phong', outline = {width = %g, colour = {1, 0, 0}}}"


def radial_profile(cover: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    y, x = np.mgrid[0:H, 0:W] + 0.5
    return np.hypot(x - W / 2, y - H / 2), cover


@pytest.mark.parametrize("width", [1.0, 1.5, 3.0])
def test_sphere_silhouette_lies_on_the_projected_outline_with_the_requested_width(write, width):
    cover = 1 - render(write, script(SPHERE, RED_LINES % width))[..., 1]
    # The outline of a sphere of radius 1 at distance 5: the cone of half-angle asin(1/5),
    # a circle of radius F tan(asin(1/5)) = F / sqrt(24) pixels about the centre.
    r_outline = F / math.sqrt(24)
    rho, c = radial_profile(cover)
    inked = c > 0.5
    assert inked.any()
    assert np.abs(rho[inked] - r_outline).max() <= width / 2 + 0.75   # within a pixel of the outline
    assert c[np.abs(rho - r_outline) > width / 2 + 1.5].max() == 0    # and nowhere else
    # Across the outline (the centre row and column, both sides) the ink adds up to the width.
    crossings = [cover[H // 2, : W // 2], cover[H // 2, W // 2:], cover[: H // 2, W // 2], cover[H // 2:, W // 2]]
    for ink in crossings:
        assert ink.sum() == pytest.approx(width, abs=0.3)
    # Anti-aliased: partly covered pixels at the line's sides.
    assert ((c > 0.05) & (c < 0.95)).sum() > 20


def test_outlines_work_with_another_camera(write):
    # An orthographic camera as wide at distance 5 as the pinhole: the outline is the
    # sphere's own radius, F / 5 pixels.
    cover = 1 - render(write, script(SPHERE, RED_LINES % 2, ", lens = {type = 'ortho', focal_distance = 5}"))[..., 1]
    rho, c = radial_profile(cover)
    assert np.abs(rho[c > 0.5] - F / 5).max() <= 1.75
    assert cover[H // 2, : W // 2].sum() == pytest.approx(2, abs=0.3)


# A unit cube centred 4 in front of the eye, turned to show three faces.
CUBE = ("c = gr.cube('c')\nc:set_material(m)\nc:translate(-0.5, -0.5, -0.5)\nc:rotate('y', 35)\n"
        "c:rotate('x', 25)\nc:translate(0, 0, -4)\nroot:add_child(c)")


def rot(axis: str, deg: float) -> np.ndarray:
    c, s = math.cos(math.radians(deg)), math.sin(math.radians(deg))
    return {"x": np.array([[1, 0, 0], [0, c, -s], [0, s, c]]), "y": np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])}[axis]


def cube_corners() -> np.ndarray:
    unit = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], float) - 0.5
    return unit @ (rot("x", 25) @ rot("y", 35)).T + [0, 0, -4]


def pixel(p: np.ndarray) -> tuple[float, float]:
    """Film position (x right, y down) of world point p under the pinhole camera."""
    return W / 2 + F * p[0] / -p[2], H / 2 - F * p[1] / -p[2]


def near(cover: np.ndarray, xy) -> float:
    """The most ink within a pixel of film position xy."""
    i, j = int(xy[1]), int(xy[0])
    return cover[i - 1:i + 2, j - 1:j + 2].max()


@pytest.mark.parametrize("crease", [40, 100])
def test_crease_lines_on_a_cube_follow_its_edges_not_its_faces(write, crease):
    npr = f"{{shading = 'phong', outline = {{width = 2, colour = {{1, 0, 0}}, crease = {crease}}}}}"
    cover = 1 - render(write, script(CUBE, npr))[..., 1]
    v = cube_corners()
    nearest = int(np.argmin(np.linalg.norm(v, axis=1)))
    # The three edges from the corner nearest the eye part two visible faces each: creases of
    # 90 degrees, drawn under a crease angle of 40 but not of 100.
    inner = [k for k in range(8) if bin(k ^ nearest).count("1") == 1]
    for k in inner:
        for f in (0.25, 0.5, 0.75):
            ink = near(cover, pixel(v[nearest] + f * (v[k] - v[nearest])))
            assert (ink > 0.5) if crease < 90 else (ink < 0.05), (k, f, ink)
    # The outline (the silhouette against the background) is there either way: the far ends
    # of those edges, seen past the faces, are silhouette corners.
    for k in inner:
        far = [j for j in range(8) if bin(j ^ k).count("1") == 1 and j != nearest]
        for j in far:
            assert near(cover, pixel(0.5 * (v[k] + v[j]))) > 0.5
    # No line across a flat face: each visible face's centre is far from every edge.
    for axis in range(3):
        bit = 1 << (2 - axis)
        face = [k for k in range(8) if (k & bit) == (nearest & bit)]
        assert near(cover, pixel(v[face].mean(axis=0))) == 0


def test_a_fold_of_one_object_over_itself_is_outlined(write, monkeypatch):
    # A fat torus seen a little from above: the near tube hides the far one's inside, and the
    # hole is closed. One solid, creases off: only the depth jump can find the fold.
    body = "t = gr.torus('t', 0.5)\nt:set_material(m)\nt:rotate('x', 15)\nt:translate(0, 0, -5)\nroot:add_child(t)"
    text = script(body, "{shading = 'phong', outline = {width = 1.5, colour = {1, 0, 0}, crease = 180}}")

    def lines_down_the_middle():
        column = 1 - render(write, text)[:, W // 2, 1]
        return np.flatnonzero(np.diff((column > 0.5).astype(int)) == 1)
    top, fold, bottom = lines_down_the_middle()   # the outline's top and bottom, and the fold between
    assert top + 3 < fold < bottom - 3
    monkeypatch.setattr(lines, "DEPTH_TOLERANCE", math.inf)   # no depth edges: no fold line
    assert len(lines_down_the_middle()) == 2


def toon_sphere(bands: int, shading="toon", light="{0, 0, 0}") -> str:
    # kd 1, a white light (at the eye), no ambient, on blue: each sphere pixel is a grey level.
    return script(SPHERE, f"{{shading = '{shading}', bands = {bands}, outline = {{width = 0}}}}",
                  lights=f"{{gr.light({light}, {{1, 1, 1}}, {{1, 0, 0}})}}", ambient="{0, 0, 0}", background="{0, 0, 1}")


@pytest.mark.parametrize("bands", [2, 3, 5])
def test_toon_shading_has_as_many_levels_as_bands(write, bands):
    img = render(write, toon_sphere(bands), f"b{bands}.lua")
    grey = img[..., 0] == img[..., 2]   # the sphere's pixels (the background is blue)
    levels = np.unique(img[grey][:, 0])
    # floor(n.l * bands) of bands - 1 steps: 0, 1/(bands - 1), ..., 1.
    assert levels == pytest.approx(np.arange(bands) / (bands - 1), abs=1e-6)
    smooth = render(write, toon_sphere(bands, "phong"), f"p{bands}.lua")
    assert len(np.unique(smooth[smooth[..., 0] == smooth[..., 2]][:, 0])) > 50   # Phong: a continuum


def test_toon_quantises_the_specular_highlight_to_a_hard_spot(write):
    text = toon_sphere(3).replace("{1, 1, 1}, {0, 0, 0}, 1)", "{0, 0, 0}, {0.5, 0.5, 0.5}, 20)")
    img = render(write, text)
    grey = img[..., 0] == img[..., 2]
    # ks 0.5 where (r.v)^20 > 1/2, 0 elsewhere: two values, and the spot is the cap of
    # directions within acos(2^(-1/20)) of the mirror one.
    assert set(np.unique(img[grey][:, 0]).tolist()) == {0.0, 0.5}


def test_hatching_inks_a_share_of_the_paper_equal_to_the_darkness():
    for d in np.linspace(0.05, 0.95, 10):
        ink = hatching.ink(np.full((120, 120), d, np.float32))
        assert ink.mean() == pytest.approx(d, abs=0.02)
    shares = [hatching.ink(np.full((60, 60), d, np.float32)).mean() for d in np.linspace(0, 1, 21)]
    assert np.all(np.diff(shares) > 0) and shares[0] == 0 and shares[-1] == pytest.approx(1)


def test_hatching_density_rises_with_the_rendered_darkness(write):
    side = toon_sphere(3, light="{-6, 3, -2}")   # lit from the upper left: three broad bands
    text = side.replace("outline = {width = 0}", "outline = {width = 0}, hatching = true")
    tone = render(write, side, "tone.lua")
    ink = 1 - render(write, text, "hatch.lua")[..., 1]
    # Each toon band (levels 0, 1/2, 1) is inked by 1 - its level on average, away from the
    # band's borders; the background is paper.
    y, x = np.mgrid[0:H, 0:W] + 0.5
    inside = np.hypot(x - W / 2, y - H / 2) < F / math.sqrt(24) - 1
    level = tone[..., 0]
    same = np.ones_like(inside)
    for dy in (-2, 0, 2):
        for dx in (-2, 0, 2):
            same &= np.roll(level, (dy, dx), (0, 1)) == level
    means = []
    for v in (0.0, 0.5, 1.0):
        region = inside & same & (level == v)
        assert region.sum() > 30, v
        means.append(ink[region].mean())
        assert means[-1] == pytest.approx(1 - v, abs=0.08), v
    assert means[0] > means[1] > means[2]
    outside = np.hypot(x - W / 2, y - H / 2) > F / math.sqrt(24) + 1
    assert ink[outside].max() < 1e-6


PAINT = ("s = gr.nh_sphere('s', {-0.6, 0, -5}, 1)\nred = gr.material({0.9, 0.2, 0.1}, {0, 0, 0}, 1)\n"
         "s:set_material(red)\nroot:add_child(s)\n" + CUBE)


def painted(seed: int | None) -> str:
    paint = "" if seed is None else f", painterly = {{brush = 6, layers = 3, seed = {seed}}}"
    return script(PAINT, f"{{shading = 'phong', outline = {{width = 0}}{paint}}}",
                  lights="{gr.light({-3, 3, 0}, {0.8, 0.8, 0.8}, {1, 0, 0})}", ambient="{0.2, 0.2, 0.2}",
                  background="{top = {0.4, 0.6, 0.9}, bottom = {0.9, 0.8, 0.6}}")


def test_painterly_is_deterministic_per_seed_and_changes_the_image(write):
    plain = render(write, painted(None), "plain.lua")
    a = render(write, painted(7), "a.lua")
    again = render(write, painted(7), "b.lua", threads=1)
    other = render(write, painted(8), "c.lua")
    assert np.array_equal(a, again)                  # same seed (any thread count): same bits
    assert not np.array_equal(a, other)              # another seed: other strokes
    changed = np.abs(a - plain).max(axis=-1) > 0.02
    assert 0.2 < changed.mean() < 0.98               # painted over, not replaced
    assert np.abs(a.mean(axis=(0, 1)) - plain.mean(axis=(0, 1))).max() < 0.05   # the same picture
    # Strokes are flat colour: far fewer distinct colours than the smooth shading has.
    assert len(np.unique(a.reshape(-1, 3), axis=0)) < 0.5 * len(np.unique(plain.reshape(-1, 3), axis=0))


def test_lines_and_hatching_are_the_same_at_any_thread_count(write):
    text = script(SPHERE + "\n" + CUBE.replace("-4)", "-6)"), "{hatching = true}",
                  lights="{gr.light({-3, 3, 0}, {0.8, 0.8, 0.8}, {1, 0, 0})}", ambient="{0.2, 0.2, 0.2}")
    assert np.array_equal(render(write, text, threads=1), render(write, text, threads=2))


def test_the_geometry_buffer_in_bands_draws_the_same_lines(write, monkeypatch):
    import raytracer.npr as npr
    text = script(SPHERE + "\n" + CUBE.replace("-4)", "-6)"), "{hatching = true, outline = {width = 3}}",
                  lights="{gr.light({-3, 3, 0}, {0.8, 0.8, 0.8}, {1, 0, 0})}", ambient="{0.2, 0.2, 0.2}")
    whole = render(write, text, "whole.lua")
    monkeypatch.setattr(npr, "BAND_ROWS", 7)   # bands that cut through the lines
    assert np.array_equal(render(write, text, "bands.lua"), whole)


def test_toon_under_another_integrator_warns_and_keeps_the_lines(write):
    from raytracer.errors import SceneWarning
    text = script(SPHERE, RED_LINES.replace("'phong'", "'toon'") % 2, ", integrator = 'path'")
    with pytest.warns(SceneWarning, match="npr shading 'toon' quantises the Whitted integrator's Phong terms"):
        img = render(write, text)
    left = img[H // 2, : W // 2]   # the outline's left crossing: fully inked red pixels
    line = (left[:, 0] > 0.9) & (left[:, 1] < 0.05)
    assert 1 <= line.sum() <= 2 and abs(np.flatnonzero(line).mean() + 0.5 - (W / 2 - F / math.sqrt(24))) < 1.5


def test_no_npr_option_renders_as_before(write):
    plain = script(SPHERE, "nil")
    assert "npr" not in raytracer.load(write("p.lua", plain))[0].options


def test_edge_windows_match_a_brute_force_distance():
    rng = np.random.default_rng(1)
    e = rng.random((40, 63)) < 0.03
    yy, xx = np.mgrid[0:40, 0:64]
    for radius in (0.5, 1.3, 3.0, 4.5):
        want = np.zeros((40, 64), bool)
        for y, x in zip(*np.nonzero(e)):
            want |= (xx - x - 0.5) ** 2 + (yy - y) ** 2 <= radius ** 2
        assert np.array_equal(lines._inked_across(e, 64, radius), want), radius


BAD = [
    ("{shading = 'cel'}", "options.npr.shading: one of 'phong', 'toon' expected, got 'cel'"),
    ("{bands = 1}", "options.npr.bands: number >= 2 expected, got 1"),
    ("{bands = 2.5}", "options.npr.bands: whole number expected, got 2.5"),
    ("{outline = {width = -1}}", "options.npr.outline.width: a width in pixels from 0 to 64 expected, got -1"),
    ("{outline = {crease = 200}}", "options.npr.outline.crease: degrees from 0 to 180 expected, got 200"),
    ("{outline = {colour = 'red'}}", "options.npr.outline.colour: number expected, got the string 'red'"),
    ("{hatching = 1}", "options.npr.hatching: true or false expected, got the number 1"),
    ("{painterly = {layers = 0}}", "options.npr.painterly.layers: number >= 1 expected, got 0"),
    ("{painterly = {brush = 0}}", "options.npr.painterly.brush: a radius in pixels from 0.5 to 256 expected, got 0"),
    ("{outlines = {}}", "options.npr: unknown field 'outlines'"),
    ("'toon'", "options.npr: table expected, got the string 'toon'"),
]


@pytest.mark.parametrize("npr, message", BAD, ids=[b[0] for b in BAD])
def test_bad_npr_options_are_refused_with_their_line(write, load, npr, message):
    with pytest.raises(SceneError) as e:
        load(write("bad.lua", script(SPHERE, npr)))
    assert message in str(e.value)
    assert e.value.line == 6


def test_a_bad_npr_option_is_one_line_from_rt(write, tmp_path):
    write("bad.lua", script(SPHERE, "{bands = 0}"))
    r = subprocess.run([sys.executable, "-m", "raytracer", "bad.lua", "-q"], cwd=tmp_path, capture_output=True,
                       text=True, timeout=120)
    assert r.returncode == 2
    assert r.stderr.strip() == "bad.lua:6: gr.render: options.npr.bands: number >= 2 expected, got 0"
