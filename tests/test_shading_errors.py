"""Argument errors of the material table form, textures and bump maps: one line naming
the scene file and the line of the bad call, what was expected, what was given, and a
"did you mean" for misspelt field names."""
from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

from raytracer.errors import RtError

SETUP = [
    "local root = gr.node('root')",
    "local s = gr.sphere('s')",
    "local plain = gr.node('plain')",
    "local mat = gr.material({1, 0, 0}, {0, 0, 0}, 10)",
    "root:add_child(s)",
]
BAD_LINE = len(SETUP) + 1
RENDER = "gr.render(root, 'x.png', 4, 4, {0, 0, 5}, {0, 0, -1}, {0, 1, 0}, 50, {0, 0, 0}, {})"

CASES = [
    ("misspelt material field", "gr.material{kd = {1, 1, 1}, transmitt = 1}", ["unknown field 'transmitt'",
                                                                              "did you mean 'transmit'"]),
    ("misspelt ior", "gr.material{iro = 1.3}", ["did you mean 'ior'"]),
    ("ior zero", "gr.material{transmit = 1, ior = 0}", ["ior: number > 0 expected, got 0"]),
    ("ior a string", "gr.material{ior = 'glass'}", ["ior: number expected, got the string 'glass'"]),
    ("negative transmit", "gr.material{transmit = -0.5}", ["transmit: numbers >= 0 expected"]),
    ("negative absorption", "gr.material{absorption = {0, -1, 0}}", ["absorption: numbers >= 0 expected"]),
    ("absorption 2-tuple", "gr.material{absorption = {1, 2}}", ["absorption: 3-tuple expected, got a table of 2"]),
    ("roughness above 1", "gr.material{roughness = 1.5}", ["roughness: a number in [0, 1] expected, got 1.5"]),
    ("negative emission", "gr.material{emission = {1, -1, 1}}", ["emission: numbers >= 0 expected (radiance)"]),
    ("misspelt emission", "gr.material{emision = 2}", ["unknown field 'emision'", "did you mean 'emission'"]),
    ("light_samples 0", "gr.material{emission = 1, light_samples = 0}", ["light_samples: number >= 1 expected, got 0"]),
    ("glossy_samples fraction", "gr.material{roughness = 0.2, glossy_samples = 2.5}",
     ["glossy_samples: whole number expected, got 2.5"]),
    ("glossy_samples too many", "gr.material{roughness = 0.2, glossy_samples = 64}",
     ["glossy_samples: a whole number in 1..32 expected, got 64"]),
    ("texture not found", "gr.texture('nothere.png')", ["gr.texture: cannot find image file 'nothere.png'"]),
    ("texture not an image", "gr.texture('notes.txt')", ["an image file (.png, .jpg, .jpeg, .exr) expected",
                                                          "'notes.txt'"]),
    ("texture a number", "gr.texture(5)", ["argument 1 (image file name): string expected, got the number 5"]),
    ("texture unreadable", "gr.texture('broken.png')", ["cannot read image file 'broken.png'"]),
    ("texture scale 3-tuple", "gr.texture('ok.png', {scale = {1, 2, 3}})", ["options.scale: 2-tuple expected"]),
    ("texture option misspelt", "gr.texture('ok.png', {ofset = 0.5})", ["did you mean 'offset'"]),
    ("checker misspelt", "gr.checker{scael = 2}", ["unknown field 'scael'", "did you mean 'scale'"]),
    ("checker scale zero", "gr.checker{scale = 0}", ["checker.scale: non-zero numbers expected"]),
    ("checker colour", "gr.checker{a = {1, 2}}", ["checker.a: 3-tuple expected"]),
    ("noise octaves 0", "gr.noise{octaves = 0}", ["noise.octaves: number >= 1 expected, got 0"]),
    ("noise octaves 1.5", "gr.noise{octaves = 1.5}", ["noise.octaves: whole number expected"]),
    ("marble space", "gr.marble{space = 'wrld'}", ["'object' or 'world' expected, got 'wrld'",
                                                   "did you mean 'world'"]),
    ("wood misspelt rings", "gr.wood{ring = 3}", ["did you mean 'rings'"]),
    ("positional procedural", "gr.checker({1, 1, 1})", ["named fields expected"]),
    ("set_texture of a material", "s:set_texture(mat)", ["texture or image file name expected, got a material"]),
    ("set_texture of a number", "s:set_texture(5)", ["texture or image file name expected, got the number 5"]),
    ("set_texture of a mesh file", "s:set_texture('cow.obj')", ["a texture or an image file name", "'cow.obj'"]),
    ("set_texture on a plain node", "plain:set_texture(gr.checker{})", ["Geometry node expected"]),
    ("set_texture with a dot", "s.set_texture(gr.checker{})", ["colon"]),
    ("set_bump strength", "s:set_bump(gr.noise{}, 'lots')", ["argument 2 (strength): number expected"]),
    ("set_bump of a light", "s:set_bump(gr.light({0, 0, 0}, {1, 1, 1}, {1, 0, 0}))",
     ["texture or image file name expected, got a light"]),
    ("set_bump missing file", "s:set_bump('bumps.png', 0.1)", ["set_bump: cannot find image file 'bumps.png'"]),
    ("texture as material", "s:set_material(gr.checker{})", ["material expected, got a texture"]),
]


@pytest.fixture
def scene_dir(tmp_path):
    Image.fromarray(np.zeros((2, 2, 3), np.uint8), "RGB").save(tmp_path / "ok.png")
    (tmp_path / "broken.png").write_bytes(b"not a png at all")
    (tmp_path / "notes.txt").write_text("hello")
    return tmp_path


@pytest.mark.parametrize("bad,fragments", [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_bad_shading_call_names_file_and_line(scene_dir, load, bad, fragments):
    path = scene_dir / "scene.lua"
    path.write_text("\n".join(SETUP + [bad, RENDER]) + "\n")
    with pytest.raises(RtError) as e:
        load(path)
    err = e.value
    assert (err.path, err.line) == (str(path), BAD_LINE), str(err)
    assert str(err) == f"{path}:{BAD_LINE}: {err.message}" and "\n" not in str(err)
    for f in fragments:
        assert f in err.message, err.message


def test_good_shading_calls_load(scene_dir, load):
    good = ["local g = gr.material{kd = {0, 0, 0}, transmit = 1, ior = 1.5, absorption = {0.1, 0.2, 0.3},"
            " roughness = 0, emission = 0}",
            "s:set_material(g)", "s:set_texture('ok.png')", "s:set_bump(gr.noise{scale = 4}, 0.02)",
            "local t = gr.texture('ok.png', {scale = {2, 3}, offset = 0.5})",
            "local w = gr.wood{rings = 6, turbulence = 0.2, space = 'world'}"]
    path = scene_dir / "good.lua"
    path.write_text("\n".join(SETUP + good + [RENDER]) + "\n")
    job = load(path)[0]
    m = job.flat.materials[0]
    assert m.transmit == (1, 1, 1) and m.ior == 1.5 and m.absorption == (0.1, 0.2, 0.3)
    assert m.texture.path == "ok.png" and m.bump.kind == "noise" and m.bump_strength == 0.02


def test_cli_reports_a_shading_error_on_one_line_with_exit_2(scene_dir, run_rt):
    (scene_dir / "bad.lua").write_text("\n".join(SETUP + ["gr.material{shinyness = 3}", RENDER]) + "\n")
    proc = run_rt("bad.lua", cwd=scene_dir)
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in proc.stderr
    assert lines[0].startswith(f"bad.lua:{BAD_LINE}: gr.material: table form: unknown field 'shinyness'")
    assert "did you mean 'shininess'" in lines[0]
