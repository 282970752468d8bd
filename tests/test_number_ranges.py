"""Numbers beyond range (issue 14, class 5): every number is range-checked where it enters
(the render settings' bounds are the core's schema, _core.render_settings), each refusal is
one line with exit 2, and the core never hands Embree a ray that is not finite in float."""
from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from raytracer import _core

SCENE = """root = gr.node('root')
s = gr.sphere('s'); s:set_material(gr.material({{1, 0, 0}}, {{0, 0, 0}}, 10)); root:add_child(s)
gr.render(root, 'out.png', 8, 8, {eye}, {{0, 0, -1}}, {{0, 1, 0}}, 50, {{0.3, 0.3, 0.3}}, {{}}, {opts})
"""


def rt(tmp_path, *flags, eye="{0, 0, 5}", opts="{}"):
    (tmp_path / "s.lua").write_text(SCENE.format(eye=eye, opts=opts))
    return subprocess.run([sys.executable, "-m", "raytracer", "s.lua", "-o", "out.png", "--quiet", *flags],
                          cwd=tmp_path, capture_output=True, text=True)


def refused(p, line: str):
    assert p.returncode == 2, p.stderr
    assert "Traceback" not in p.stderr
    assert p.stderr.strip().splitlines()[-1] == line


@pytest.mark.parametrize("opts,line", [
    ("{max_depth = 2^40}", "options.max_depth: at most 10000 expected, got 1099511627776"),
    ("{photon_k = 2^40, integrator = 'photon'}",
     "options.photon_k: at most 10000 expected, got 1099511627776"),
    ("{spp = 2^40}", "options.spp: at most 1048576 expected, got 1099511627776"),
    ("{seed = 2^40}", "options.seed: at most 4294967295 expected, got 1099511627776"),
    ("{exposure = 2000}", "options.exposure: stops from -64 to 64 expected, got 2000"),
    ("{lens = {type = 'thin', aperture = 1e308}}", "options.lens.aperture: a lens diameter from 0 to 1e+09 expected, "
                                                   "got 1e+308"),
])
def test_options_beyond_range_are_one_line(tmp_path, opts, line):
    refused(rt(tmp_path, opts=opts), f"s.lua:3: gr.render: {line}")


@pytest.mark.parametrize("flags,line", [
    (["--threads", "99999999999"], "argument --threads: expected a whole number from 0 to 4096, got '99999999999'"),
    (["--max-depth", "99999999999"],
     "argument --max-depth: expected a whole number from 0 to 10000, got '99999999999'"),
    (["--spp", "1000000000000"], "argument --spp: expected a whole number from 1 to 1048576, got '1000000000000'"),
    (["--exposure", "2000"], "argument --exposure: expected stops from -64 to 64, got '2000'"),
    (["--fps", "nan"], "argument --fps: expected a number, got 'nan'"),
    (["--background", "nan,nan,nan"], "argument --background: expected R,G,B, R,G,B:R,G,B (top:bottom) of finite "
                                      "numbers or an image path (.exr, .png, .jpg), got 'nan,nan,nan'"),
    (["--lens", "thin", "--aperture", "1e308"], "argument --aperture: expected a lens diameter from 0 to 1e+09, "
                                                "got '1e308'"),
])
def test_flags_beyond_range_are_one_line(tmp_path, flags, line):
    refused(rt(tmp_path, *flags), f"rt: error: {line}")


def test_a_camera_beyond_float_is_refused(tmp_path):
    refused(rt(tmp_path, eye="{0, 0, 1e39}"),
            "s.lua:3: gr.render: argument 5 (eye): coordinates within +-1e+30 expected, got {0, 0, 1e+39}")


def test_the_core_never_traces_a_ray_beyond_float(tmp_path):
    """Rays whose origin is not finite in float are not traced (Embree would abort the
    process): they miss and see the background, and the rest of the batch is traced."""
    from raytracer.api import load
    from raytracer.driver import build_core_scene

    (tmp_path / "s.lua").write_text(SCENE.format(eye="{0, 0, 5}", opts="{}"))
    job = load(tmp_path / "s.lua")[0]
    scene = build_core_scene(job)
    camera = job.camera(8, 8)
    options = _core.IntegratorOptions(ambient=[1, 1, 1], background_top=[0, 0, 1], background_bottom=[0, 0, 1],
                                      threads=1)
    xy = np.array([[4.5, 4.5]], np.float32)
    near, _ = _core.testing.render_whitted(scene, camera, xy, options)
    far, _ = _core.testing.render_whitted(scene, {**camera, "eye": (0.0, 0.0, 1e39)}, xy, options)
    assert near[0, 0] > 0.5 and near[0, 2] < 0.1    # the red sphere
    assert np.allclose(far[0], [0, 0, 1])            # the background, and no abort


def test_the_schema_bounds_every_integer_setting():
    """Each whole-number setting has a maximum (the core holds them in 32 bits at most)."""
    for name, s in _core.render_settings.items():
        if s.type == _core.SettingType.integer:
            assert s.maximum is not None and s.maximum <= 2**32 - 1, name
