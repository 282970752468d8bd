"""Property-based test of the gr API (issue 14, "Fuzzing"): random sequences of gr calls with
random arguments, mostly valid and often not (wrong types, nil, NaN, infinities, huge and
negative numbers, odd strings, nodes where materials belong), written as scene text and run
through the `rt` command. Whatever the script, rt must end in an image (exit 0, the file
written) or in one error line (exit 2, nothing written); never a traceback, another exit
status or a hang.

Black-box on purpose: scene text in, exit status, stderr and the image out, so it checks any
rewrite of raytracer/lua and raytracer/scene the same way. RT_GR_FUZZ_EXAMPLES sets how many
scenes are tried (default 40, about half a second each); hypothesis shrinks a failing one
and prints its scene."""
from __future__ import annotations

import os
import subprocess
import sys

import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

pytestmark = pytest.mark.slow

EXAMPLES = int(os.environ.get("RT_GR_FUZZ_EXAMPLES", "40"))
OBJ = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 3 4\n"

def mostly(good, bad, odds: int = 10):
    """`good`, and one time in about `odds` `bad`: a scene with one bad argument ends in its
    error, so most arguments must be good for many scenes to render (most do)."""
    return st.one_of(*[good] * (odds - 1), bad)


# Numbers as Lua writes them: ordinary ones, and the edges a careless or hostile script gives.
EDGE_NUMBERS = ["0", "-0.0", "1e308", "-1e308", "1/0", "-1/0", "0/0", "2^40", "-2^31", "2^63", "math.huge",
                "1e-320", "0.5", "3", "-1"]
number = mostly(st.one_of(st.integers(-4, 4).map(str), st.floats(-20, 20, allow_nan=False).map(lambda x: f"{x:.3g}")),
                st.sampled_from(EDGE_NUMBERS), odds=15)
good_vec = st.tuples(number, number, number).map(lambda v: "{" + ", ".join(v) + "}")
bad_vec = st.sampled_from(["{1, 2}", "{}", "{1, 2, 3, 4}", "{1, 'x', 3}", "'red'", "nil", "{x = 1, y = 2, z = 3}",
                           "{{1}, 2, 3}", "{0/0, 0/0, 0/0}", "{1/0, 0, 0}"])
vec = mostly(good_vec, bad_vec)
colour = mostly(st.tuples(*[st.sampled_from(["0", "0.2", "0.5", "0.9", "1"])] * 3)
                .map(lambda v: "{" + ", ".join(v) + "}"), st.one_of(good_vec, bad_vec))
name = mostly(st.sampled_from(["'a'", "'node'", "'b c'"]), st.sampled_from(
    ["''", "'\\0'", "'\\xff\\xfe'", "'\\r\\27[31m'", "3", "nil", "{}", "'" + "x" * 300 + "'"]))
axis = mostly(st.sampled_from(["'x'", "'y'", "'z'"]), st.sampled_from(["'w'", "'X'", "1", "nil", "''"]))
size = mostly(st.sampled_from(["1", "2", "4", "8"]), st.sampled_from(["0", "-3", "2.5", "'8'", "nil", "1e9",
                                                                      "100000", "0/0", "2^40"]))

OPTION_VALUES = {
    "spp": ["1", "2", "4", "0", "-1", "2^40", "'x'", "1.5"],
    "integrator": ["'whitted'", "'path'", "'photon'", "'paht'", "3"],
    "max_depth": ["0", "1", "3", "-1", "2^40", "0/0"],
    "photons": ["10", "100", "0", "2^40"],
    "photon_k": ["1", "5", "0", "2^40"],
    "filter": ["'box'", "'tent'", "'mitchell:1.5'", "'gaussian:40'", "'blur'"],
    "sampler": ["'sobol'", "'stratified'", "'halton'"],
    "tonemap": ["'clamp'", "'srgb'", "'filmic'", "'aces'"],
    "exposure": ["0", "-1", "2000", "0/0"],
    "seed": ["0", "7", "-1", "2^40"],
    "background": ["{0.1, 0.2, 0.3}", "{{0.3, 0.4, 0.6}, {0, 0, 0}}", "'nothere.exr'", "{0/0, 0, 0}"],
    "lens": ["{type = 'thin', aperture = 0.1}", "{type = 'fisheye', fov = 400}", "{type = 'ortho'}",
             "{type = 'panorama'}", "{type = 'pinhole', aperture = 1e308}", "{type = 'telescope'}"],
    "shutter": ["{0, 1}", "{1, 0}", "{0/0, 1}"],
    "noise_threshold": ["0", "0.05", "-1"],
    "min_spp": ["1", "2", "0"],
    "colour": ["1"],
}
options = st.dictionaries(st.sampled_from(sorted(OPTION_VALUES)), st.just(None), max_size=4).flatmap(
    lambda keys: st.tuples(*[mostly(st.sampled_from(OPTION_VALUES[k][:2]), st.sampled_from(OPTION_VALUES[k]), 4)
                             .map(lambda v, k=k: f"{k} = {v}") for k in keys])
).map(lambda items: "{" + ", ".join(items) + "}")


@st.composite
def scene(draw) -> str:
    """A script of 1 to 14 gr statements over a growing pool of variables, then gr.render."""
    lines = ["root = gr.node('root')"]
    nodes, materials, lights, others = ["root"], [], [], []

    def var(pool, fallback="nil"):
        pools = [p for p in (pool, nodes, materials, lights, others) if p]
        if not pools or draw(st.integers(0, 19)) == 0:
            return draw(st.sampled_from([fallback, "3", "'s'", "{}", "true"]))
        chosen = pool if pool and draw(st.integers(0, 15)) else draw(st.sampled_from(pools))
        return draw(st.sampled_from(chosen))

    def node(geometry=False):
        """A node variable (a geometry node, if there is one, for what only they take)."""
        pool = [n for n in nodes if n != "root"] if geometry and len(nodes) > 1 else nodes
        return var(pool) if draw(st.integers(0, 9)) == 0 else draw(st.sampled_from(pool))

    def value():
        return draw(st.one_of(number, vec, name, st.sampled_from(["nil", "true", "{}", "function() end"]),
                              st.sampled_from(nodes + materials + lights)))

    makers = [
        lambda: f"gr.node({draw(name)})", lambda: f"gr.sphere({draw(name)})", lambda: f"gr.cube({draw(name)})",
        lambda: f"gr.cylinder({draw(name)})", lambda: f"gr.cone({draw(name)})", lambda: f"gr.disc({draw(name)})",
        lambda: f"gr.rectangle({draw(name)})", lambda: f"gr.plane({draw(name)})",
        lambda: f"gr.torus({draw(name)}, {draw(number)})",
        lambda: f"gr.nh_sphere({draw(name)}, {draw(vec)}, {draw(number)})",
        lambda: f"gr.nh_box({draw(name)}, {draw(vec)}, {draw(number)})",
        lambda: f"gr.joint({draw(name)}, {draw(vec)}, {draw(vec)})",
        lambda: f"gr.mesh({draw(name)}, {draw(st.sampled_from(['tri.obj', 'tri.obj', 'nothere.obj', 'bad.obj']))!r})",
        lambda: f"gr.mesh({draw(name)}, {{{draw(vec)}, {draw(vec)}, {draw(vec)}}}, "
                f"{{{draw(st.sampled_from(['{1, 2, 3}', '{0, 1, 2}', '{1, 2, 9}', '{1, 1, 1}', '{}']))}}})",
        lambda: f"gr.blob({draw(name)}, {{{{0, 0, 0, {draw(number)}, {draw(number)}}}}}, {draw(number)})",
        lambda: f"gr.{draw(st.sampled_from(['union', 'intersection', 'difference']))}({var(nodes)}, {var(nodes)})",
    ]
    for _ in range(draw(st.integers(1, 10))):
        kind = draw(st.integers(0, 9))
        if kind <= 2:
            v = f"n{len(nodes)}"
            lines.append(f"{v} = {draw(st.sampled_from(makers))()}")
            nodes.append(v)
            if draw(st.booleans()):
                lines.append(f"{node()}:add_child({v})")
        elif kind == 3:
            v = f"m{len(materials)}"
            lines.append(f"{v} = " + draw(st.sampled_from([
                f"gr.material({draw(colour)}, {draw(colour)}, {draw(number)})",
                f"gr.material({draw(colour)}, {draw(colour)}, {draw(number)}, {draw(number)})",
                f"gr.material{{kd = {draw(colour)}, transmit = {draw(number)}, ior = {draw(number)}}}",
                f"gr.material{{kd = {draw(colour)}, reflect = {draw(number)}}}",
                f"gr.material({draw(colour)}, {draw(colour)}, {draw(number)})",
                f"gr.material({value()})"])))
            materials.append(v)
        elif kind == 4:
            v = f"l{len(lights)}"
            extra = draw(st.sampled_from(["", f", {{radius = {draw(number)}, samples = {draw(size)}}}"]))
            lines.append(f"{v} = gr.light({draw(vec)}, {draw(colour)}, {draw(vec)}{extra})")
            lights.append(v)
        elif kind == 5:
            lines.append(f"{node()}:add_child({var(nodes)})")
        elif kind == 6:
            lines.append(f"{node(True)}:set_material({var(materials)})")
        elif kind == 7:
            n = node()
            lines.append(draw(st.sampled_from([f"{n}:rotate({draw(axis)}, {draw(number)})",
                                               f"{n}:scale({draw(number)}, {draw(number)}, {draw(number)})",
                                               f"{n}:translate({draw(number)}, {draw(number)}, {draw(number)})",
                                               f"{n}:motion{{translate = {draw(vec)}}}"])))
        elif kind == 8:
            n = node(True)
            lines.append(draw(st.sampled_from([
                f"{n}:set_texture(gr.checker{{a = {draw(colour)}, b = {draw(colour)}, scale = {draw(number)}}})",
                f"{n}:set_texture({draw(st.sampled_from(['tex.png', 'nothere.png', 'tri.obj']))!r})",
                f"{n}:set_bump({draw(st.sampled_from(['tex.png', 'nothere.png']))!r}, {draw(number)})"])))
        elif draw(st.integers(0, 3)) == 0:
            lines.append(f"{node()}:add_child({value()})")
    light_list = draw(mostly(st.just("{" + ", ".join(lights) + "}"), st.sampled_from(["{}", "nil", "{3}"])))
    lines.append(f"gr.render({draw(mostly(st.just('root'), st.just(node())))}, 'out.png', {draw(size)}, {draw(size)}, {draw(vec)}, "
                 f"{draw(mostly(st.just('{0, 0, -1}'), vec, 3))}, {draw(mostly(st.just('{0, 1, 0}'), vec, 3))}, "
                 f"{draw(mostly(st.just('50'), st.sampled_from(['0', '180', '1e308', '0/0'])))}, {draw(colour)}, {light_list}, "
                 f"{draw(options)})")
    return "\n".join(lines) + "\n"


@pytest.fixture(scope="module")
def stage(tmp_path_factory):
    d = tmp_path_factory.mktemp("gr_fuzz")
    (d / "tri.obj").write_text(OBJ)
    (d / "bad.obj").write_bytes(b"v 0 0 0\nv 1 \xff 0\nf 1 2 3\n")
    from PIL import Image
    Image.new("RGB", (4, 4), (200, 30, 30)).save(d / "tex.png")
    return d


def check(folder, text: str) -> int:
    (folder / "s.lua").write_text(text, encoding="utf-8", errors="surrogateescape")
    out = folder / "out.png"
    out.unlink(missing_ok=True)
    p = subprocess.run([sys.executable, "-m", "raytracer", "s.lua", "-q"], cwd=folder, capture_output=True,
                       timeout=300, errors="backslashreplace")
    assert "Traceback" not in p.stderr, f"a traceback for this scene:\n{text}\n{p.stderr}"
    assert p.returncode in (0, 2), f"exit {p.returncode} for this scene:\n{text}\n{p.stderr}"
    errors = [line for line in p.stderr.splitlines() if ": warning: " not in line]
    if p.returncode == 0:
        assert out.is_file(), f"exit 0 but no image for this scene:\n{text}"
        assert not errors, f"exit 0 with error output for this scene:\n{text}\n{p.stderr}"
    else:
        assert len(errors) == 1 and errors[0].strip(), f"not one error line for this scene:\n{text}\n{p.stderr}"
        assert not out.exists(), f"an image written despite the error, for this scene:\n{text}"
    return p.returncode


@settings(max_examples=EXAMPLES, deadline=None, suppress_health_check=[HealthCheck.too_slow,
                                                                       HealthCheck.function_scoped_fixture])
@given(text=scene())
def test_any_gr_script_ends_in_an_image_or_one_line(stage, text):
    event(f"exit {check(stage, text)}")   # --hypothesis-show-statistics: how many rendered


@pytest.mark.parametrize("text", [
    # Shapes of script hypothesis found worth keeping (and the ones the issue names).
    "gr.render(gr.node('r'), 'out.png', 4, 4, {0, 0, 1e39}, {0, 0, -1}, {0, 1, 0}, 50, {0, 0, 0}, {})\n",
    "gr.render(gr.node('r'), 'out.png', 4, 4, {0, 0, 5}, {0, 0, -1}, {0, 1, 0}, 50, {0, 0, 0}, {}, "
    "{lens = {type = 'thin', aperture = 1e308}})\n",
])
def test_kept_scenes(stage, text):
    check(stage, text)
