"""rt explain SCENE X Y: the ray tree of one pixel, recorded by the integrators themselves
(ext/integrators/recorder.h, raytracer/explain.py). Each scene is small and written here."""
from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

import raytracer
from raytracer import api
from raytracer.explain import text

# A sphere lit by one light that a box hides from it (the box is between them).
BLOCKED = """\
red = gr.material({0.8, 0.2, 0.2}, {0.5, 0.5, 0.5}, 25)
grey = gr.material({0.5, 0.5, 0.5}, {0, 0, 0}, 1)
root = gr.node('root')
ball = gr.sphere('ball')
ball:set_material(red)
root:add_child(ball)
lid = gr.cube('lid')
lid:set_material(grey)
lid:translate(-0.5, -0.5, -0.5)
lid:scale(3, 0.2, 3)
lid:translate(0, 2.5, 2)
root:add_child(lid)
top = gr.light({0, 10, 5}, {1, 1, 1}, {1, 0, 0})
gr.render(root, 'blocked.png', 40, 30, {0, 0, 6}, {0, 0, -1}, {0, 1, 0}, 30, {0.1, 0.1, 0.1}, {top})
"""

# A mirror ball in front of a green wall, lit from the camera's side.
MIRROR = """\
chrome = gr.material({0.05, 0.05, 0.05}, {0.5, 0.5, 0.5}, 50, 0.9)
green = gr.material({0.1, 0.8, 0.1}, {0, 0, 0}, 1)
root = gr.node('root')
ball = gr.sphere('mirror_ball')
ball:set_material(chrome)
root:add_child(ball)
wall = gr.cube('wall')
wall:set_material(green)
wall:translate(-0.5, -0.5, -0.5)
wall:scale(30, 30, 1)
wall:translate(0, 0, 8)
root:add_child(wall)
lamp = gr.light({2, 3, 6}, {1, 1, 1}, {1, 0, 0})
gr.render(root, 'mirror.png', 40, 30, {0, 0, 6}, {0, 0, -1}, {0, 1, 0}, 30, {0.1, 0.1, 0.1}, {lamp})
"""

# A glass ball in front of a blue wall.
GLASS = """\
glass = gr.material{kd = {0, 0, 0}, ks = {0.9, 0.9, 0.9}, shininess = 200, transmit = 1, ior = 1.5}
blue = gr.material({0.1, 0.1, 0.8}, {0, 0, 0}, 1)
root = gr.node('root')
ball = gr.sphere('glass_ball')
ball:set_material(glass)
root:add_child(ball)
wall = gr.cube('wall')
wall:set_material(blue)
wall:translate(-0.5, -0.5, -0.5)
wall:scale(30, 30, 1)
wall:translate(0, 0, -4)
root:add_child(wall)
lamp = gr.light({2, 3, 6}, {1, 1, 1}, {1, 0, 0})
gr.render(root, 'glass.png', 40, 30, {0, 0, 6}, {0, 0, -1}, {0, 1, 0}, 30, {0.1, 0.1, 0.1}, {lamp})
"""

CENTRE = (20, 15)


@pytest.fixture
def scene(tmp_path):
    def write(source: str, name: str = "s.lua") -> str:
        path = tmp_path / name
        path.write_text(source)
        return str(path)
    return write


def _rays(t: dict):
    """Every ray node of the tree, depth first."""
    def walk(n):
        yield n
        for c in n["children"]:
            yield from walk(c)
    for s in t["samples"]:
        for n in s["rays"]:
            yield from walk(n)


def _terms(t: dict, sample: int | None = None) -> np.ndarray:
    """The sum of the recorded leaf terms (not the reflected / refracted / indirect sums,
    which are their subtrees')."""
    total = np.zeros(3)
    for s in t["samples"]:
        if sample is not None and s["sample"] != sample:
            continue
        for n in (n for n in _rays({"samples": [s]})):
            for term in n["terms"]:
                if term["term"] not in ("reflected", "refracted", "indirect"):
                    total += term["value"]
            for sh in n["shadow_rays"]:
                for term in sh["terms"]:
                    total += term["value"]
    return total


def test_blocked_light_names_the_blocker(scene):
    path = scene(BLOCKED)
    t = api.explain(path, *CENTRE)
    camera = t["samples"][0]["rays"][0]
    assert camera["hit"]["node"]["kind"] == "shape"
    (shadow,) = camera["shadow_rays"]
    assert shadow["blocked"] and shadow["terms"] == []
    blocker = shadow["first_surface"]["node"]
    assert blocker["kind"] == "shape" and blocker["index"] != camera["hit"]["node"]["index"]
    assert [x["term"] for x in camera["terms"]] == ["ambient"]
    out = text(t)
    assert "blocked by" in out
    assert blocker["name"] == "lid" and blocker["line"] == 7
    assert camera["hit"]["node"]["name"] == "ball" and camera["hit"]["node"]["line"] == 4
    assert camera["hit"]["material"]["line"] == 1
    assert "blocked by 'lid'" in out and f"{path}:7" in out


def test_mirror_has_a_reflected_term(scene):
    t = api.explain(scene(MIRROR), *CENTRE)
    camera = t["samples"][0]["rays"][0]
    (reflected,) = camera["children"]
    assert reflected["ray"] == "reflected ray"
    assert reflected["hit"] is not None and reflected["hit"]["kd"] == pytest.approx([0.1, 0.8, 0.1])
    term = next(x for x in camera["terms"] if x["term"] == "reflected")
    assert term["value"] == pytest.approx(reflected["total"])
    assert term["value"][1] > 0.1          # green, from the wall
    assert np.allclose(reflected["throughput"], 0.9)
    assert "+ reflected" in text(t)


def test_glass_has_a_refracted_term(scene):
    t = api.explain(scene(GLASS), *CENTRE)
    camera = t["samples"][0]["rays"][0]
    kinds = [c["ray"] for c in camera["children"]]
    assert "refracted ray" in kinds and "reflected ray" in kinds
    refracted = camera["children"][kinds.index("refracted ray")]
    # Through the ball: the refracted ray meets its far side from inside, and the ray
    # refracted out there meets the blue wall.
    out = refracted["children"][[c["ray"] for c in refracted["children"]].index("refracted ray")]
    assert camera["hit"]["front"] is True and refracted["hit"]["front"] is False
    assert out["hit"]["front"] is True and out["hit"]["kd"] == pytest.approx([0.1, 0.1, 0.8])
    term = next(x for x in camera["terms"] if x["term"] == "refracted")
    assert term["value"][2] > term["value"][0]    # blue
    assert "+ refracted" in text(t)


def test_path_tracer_shows_one_path_per_sample(scene):
    t = api.explain(scene(BLOCKED), *CENTRE, integrator="path", spp=2)
    assert t["integrator"] == "path" and len(t["samples"]) == 2
    films = [tuple(s["film"]) for s in t["samples"]]
    assert films[0] != films[1]      # two different samples of the pixel
    for s in t["samples"]:
        (camera,) = s["rays"]
        assert camera["hit"] is not None
        bounces = list(_rays({"samples": [s]}))[1:]
        assert all(b["ray"] == "bounce ray" and "bsdf_sample" in b for b in bounces)
        assert all(b["bsdf_sample"]["pdf"] > 0 for b in bounces)
    assert "BSDF sample" in text(t)


@pytest.mark.parametrize("integrator, spp", [("whitted", 1), ("whitted", 3), ("path", 2), ("photon", 2)])
@pytest.mark.parametrize("source", [BLOCKED, MIRROR, GLASS], ids=["blocked", "mirror", "glass"])
def test_terms_sum_to_the_rendered_pixel(scene, source, integrator, spp):
    path = scene(source)
    loaded = raytracer.load(path)
    extra = {"photons": 2000} if integrator == "photon" else {}
    image = raytracer.render(loaded, integrator=integrator, spp=spp, **extra)
    for x, y in (CENTRE, (3, 3), (26, 11)):
        t = api.explain(loaded, x, y, integrator=integrator, spp=spp, **extra)
        for s in t["samples"]:
            assert _terms(t, s["sample"]) == pytest.approx(s["radiance"], rel=1e-9, abs=1e-12)
            assert s["terms_sum"] == pytest.approx(s["radiance"], rel=1e-9, abs=1e-12)
            # Each node's total is its own terms and its subtrees'.
            assert sum(np.array(n["total"]) for n in s["rays"]) == pytest.approx(s["radiance"], rel=1e-9, abs=1e-12)
        mean = np.mean([s["radiance"] for s in t["samples"]], axis=0)
        assert image[y, x] == pytest.approx(mean, rel=1e-6, abs=1e-7)
        assert t["colour"] == pytest.approx(image[y, x].tolist(), rel=1e-7, abs=1e-9)


def _rt(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "raytracer", "explain", *args], capture_output=True, text=True,
                          cwd=cwd)


def test_json_holds_the_same_numbers(scene):
    path = scene(MIRROR)
    run = _rt(path, "20", "15", "--json")
    assert run.returncode == 0, run.stderr
    t = json.loads(run.stdout)
    assert t == json.loads(json.dumps(api.explain(path, *CENTRE)))
    plain = _rt(path, "20", "15")
    assert plain.returncode == 0
    assert plain.stdout.rstrip("\n") == text(t)
    colour = ", ".join(f"{c:.4g}" for c in t["colour"])
    assert f"pixel colour ({colour})" in plain.stdout


@pytest.mark.parametrize("x, y", [("40", "0"), ("0", "30"), ("-1", "5"), ("3", "x")])
def test_bad_pixel_is_one_line_and_exit_2(scene, x, y):
    run = _rt(scene(BLOCKED), x, y)
    assert run.returncode == 2
    assert run.stdout == "" and len(run.stderr.splitlines()) == 1, run.stderr
    assert run.stderr.startswith("rt: explain: ")


def test_flags_apply_and_help_says_where_0_0_is(scene):
    path = scene(BLOCKED)
    run = _rt(path, "1", "1", "--size", "4x3", "--seed", "7", "--spp", "2", "--integrator", "path")
    assert run.returncode == 0, run.stderr
    assert "(4x3, 0,0 the top-left)" in run.stdout and "seed 7" in run.stdout
    assert "top-left" in _rt("--help").stdout
    assert _rt(path, "1", "1", "-o", "x.png").returncode == 2


# Three kinds of primitive side by side, left to right: a mesh (a quad facing the camera),
# a CSG solid (a sphere with a box cut away behind) and a sphere; a floor box under them.
KINDS = """\
m = gr.material({0.6, 0.6, 0.6}, {0.2, 0.2, 0.2}, 10)
root = gr.node('root')
floor = gr.cube('floor')
floor:set_material(m)
floor:translate(-0.5, -1, -0.5)
floor:scale(20, 0.5, 20)
floor:translate(0, -0.7, 0)
root:add_child(floor)
quad = gr.mesh('quad', {{-0.6, -0.6, 0}, {0.6, -0.6, 0}, {0.6, 0.6, 0}, {-0.6, 0.6, 0}}, {{0, 1, 2, 3}})
quad:set_material(m)
quad:translate(-1.6, 0, 0)
root:add_child(quad)
a = gr.sphere('a')
b = gr.cube('b')
b:translate(-0.5, -0.5, -1.5)
cut = gr.difference('cut', a, b)
cut:set_material(m)
cut:scale(0.6, 0.6, 0.6)
root:add_child(cut)
ball = gr.sphere('ball')
ball:set_material(m)
ball:scale(0.6, 0.6, 0.6)
ball:translate(1.6, 0, 0)
root:add_child(ball)
gr.render(root, 'kinds.png', 60, 20, {0, 0, 8}, {0, 0, -1}, {0, 1, 0}, 20, {0.1, 0.1, 0.1},
          {gr.light({0, 5, 8}, {1, 1, 1}, {1, 0, 0})})
"""


def test_hits_name_the_kind_of_primitive(scene):
    loaded = raytracer.load(scene(KINDS), keep_sources=True)   # names and lines kept
    kinds, names = [], []
    for x in (19, 30, 41):
        hit = api.explain(loaded, x, 10)["samples"][0]["rays"][0]["hit"]
        kinds.append((hit["node"]["kind"], hit["node"]["index"]))
        names.append((hit["node"]["name"], hit["node"]["line"]))
    assert kinds[:2] == [("mesh", 0), ("csg", 0)] and kinds[2][0] == "shape"
    floor = api.explain(loaded, 30, 19)["samples"][0]["rays"][0]["hit"]["node"]
    assert floor["kind"] == "shape" and {floor["index"], kinds[2][1]} == {0, 1}
    assert names == [("quad", 9), ("cut", 16), ("ball", 20)] and (floor["name"], floor["line"]) == ("floor", 3)


def test_more_samples_than_a_chunk(scene):
    # The core traces 256 samples a chunk: 300 take two, each sample keeps its own tree.
    t = api.explain(scene(BLOCKED), *CENTRE, spp=300)
    assert len(t["samples"]) == 300
    for s in t["samples"]:
        assert len(s["rays"]) == 1 and s["terms_sum"] == pytest.approx(s["radiance"], rel=1e-9, abs=1e-12)
    assert len({tuple(s["film"]) for s in t["samples"]}) == 300


# Fog filling space (the render option medium=) and a ball of scattering smoke behind an
# index-matched boundary, lit by a point light and an area light: Whitted gathers the
# media's single scattering by ray marching, the path tracer scatters in them.
FOG = """\
white = gr.material({0.7, 0.7, 0.7}, {0, 0, 0}, 1)
root = gr.node('root')
wall = gr.cube('wall')
wall:set_material(white)
wall:translate(-0.5, -0.5, -0.5)
wall:scale(30, 30, 1)
wall:translate(0, 0, -4)
root:add_child(wall)
ball = gr.sphere('smoke')
ball:set_material(gr.material{kd = {0, 0, 0}, transmit = 1, ior = 1})
ball:set_medium(gr.medium{sigma_a = 0.2, sigma_s = {1.5, 1.0, 0.5}, g = 0.3})
root:add_child(ball)
panel = gr.rectangle('panel')
panel:set_material(gr.material{kd = {0, 0, 0}, emission = {4, 4, 4}})
panel:rotate('x', 180)
panel:translate(0, 3, 0)
root:add_child(panel)
lamp = gr.light({2, 3, 6}, {1, 1, 1}, {1, 0, 0})
gr.render(root, 'fog.png', 40, 30, {0, 0, 6}, {0, 0, -1}, {0, 1, 0}, 30, {0.1, 0.1, 0.1}, {lamp},
          {medium = gr.medium{sigma_a = 0.01, sigma_s = 0.05, g = 0.5}})
"""


@pytest.mark.parametrize("integrator, spp", [("whitted", 1), ("whitted", 3), ("path", 4)])
def test_media_terms_sum_to_the_rendered_pixel(scene, integrator, spp):
    """In media too the tree is the render's: Whitted's in-scattering is a term of its own
    (its shadow rays from the points along the ray summed), a path's scattering vertex is a
    node of its own, and the terms add up to the rendered pixel."""
    path = scene(FOG)
    loaded = raytracer.load(path)
    image = raytracer.render(loaded, integrator=integrator, spp=spp)
    scattered = seen_vertex = False
    for x, y in (CENTRE, (3, 3), (26, 11), (20, 20)):
        t = api.explain(loaded, x, y, integrator=integrator, spp=spp)
        for s in t["samples"]:
            assert _terms(t, s["sample"]) == pytest.approx(s["radiance"], rel=1e-9, abs=1e-12)
            assert sum(np.array(n["total"]) for n in s["rays"]) == pytest.approx(s["radiance"], rel=1e-9, abs=1e-12)
        assert t["colour"] == pytest.approx(image[y, x].tolist(), rel=1e-6, abs=1e-9)
        for n in _rays(t):
            if "in_scattering" in n:
                m = n["in_scattering"]
                assert 0 < m["reached"] <= m["shadow_rays"] and m["points"] > 0
                (term,) = [q for q in n["terms"] if q["term"] == "in-scattered"]
                scattered |= max(term["value"]) > 0
            seen_vertex |= "scattered" in n
    if integrator == "whitted":
        assert scattered
        assert "in-scattered" in text(t) and "points along the ray" in text(t)
    else:
        assert seen_vertex
        assert "scatters in the medium" in text(t)


def test_a_reader_that_stops_early_is_no_traceback(scene):
    """`rt explain ... | head`: the pipe closes under rt; it stops quietly with 141 (SIGPIPE's)."""
    path = scene(MIRROR)
    p = subprocess.Popen([sys.executable, "-m", "raytracer", "explain", path, "20", "15", "--spp", "256"],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    p.stdout.read(100)
    p.stdout.close()
    err = p.stderr.read().decode()
    assert p.wait() == 141
    assert "Traceback" not in err and err == ""
