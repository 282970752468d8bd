"""The 11th gr.render argument (render options) and the CLI flags of the same names:
each field is checked with a one-line error, and a flag overrides its field."""
from __future__ import annotations

import numpy as np
import pytest

from raytracer.driver import RenderSettings, render_job

BASE = ('root = gr.node("root")\ns = gr.nh_sphere("s", {0, 0, -5}, 1)\nroot:add_child(s)\n'
        'gr.render(root, "o.png", 12, 8, {0, 0, 0}, {0, 0, -1}, {0, 1, 0}, 40, {0.3, 0.3, 0.3}, {}, OPTS)\n')


def scene(opts: str) -> str:
    return BASE.replace("OPTS", opts)


@pytest.mark.parametrize("opts, message", [
    ("{integrator = 'paht'}", "options.integrator: one of 'whitted', 'path', 'photon', 'bdpt', 'mlt', 'radiosity' expected, got 'paht' (did you mean 'path'?)"),
    ("{integrator = 'whited'}", "got 'whited' (did you mean 'whitted'?)"),
    ("{sampler = 'sobel'}", "(did you mean 'sobol'?)"),
    ("{tonemapp = 'srgb'}", "unknown field 'tonemapp' (did you mean 'tonemap'?)"),
    ("{shutter = {1, 0}}", "options.shutter: {open, close} with close >= open expected, got {1, 0}"),
    ("{shutter = 0.5}", "options.shutter: 2-tuple expected"),
    ("{lens = {type = 'thin', focal_distanse = 3}}", "unknown field 'focal_distanse' (did you mean 'focal_distance'?)"),
    ("{lens = {type = 'fisheye', fov = 400}}", "options.lens.fov: degrees above 0 and at most 360 expected, got 400"),
    ("{lens = {focal_distance = 0}}", "options.lens.focal_distance: a distance above 0 and at most 1e+15 expected, got 0"),
    ("{min_spp = 0}", "options.min_spp: number >= 1 expected, got 0"),
    ("{noise_threshold = -1}", "options.noise_threshold: a number >= 0 expected, got -1"),
    ("{background = {top = {1, 1, 1}}}", "options.background.bottom: 3-tuple expected"),
])
def test_bad_options_are_one_line_errors_at_the_render_call(write, run_rt, tmp_path, opts, message):
    write("s.lua", scene(opts))
    r = run_rt("s.lua", "-q", cwd=tmp_path)
    assert r.returncode == 2, r.stderr
    assert r.stderr.startswith("s.lua:4: gr.render: ") and message in r.stderr, r.stderr
    assert r.stderr.count("\n") == 1 and "Traceback" not in r.stderr


@pytest.mark.parametrize("flags, message", [
    (["--integrator", "raytrace"], "expected one of whitted, path, photon, bdpt, mlt, radiosity"),
    (["--shutter", "1,0"], "expected OPEN,CLOSE with CLOSE >= OPEN"),
    (["--sampler", "halton"], "expected one of stratified, sobol"),
    (["--aperture", "-1"], "expected a lens diameter from 0 to 1e+09"),
    (["--preview", "p.jpg"], "--preview: a file name ending in .png or .exr expected"),
])
def test_bad_flags_are_refused(write, run_rt, tmp_path, flags, message):
    write("s.lua", scene("{}"))
    r = run_rt("s.lua", "-q", *flags, cwd=tmp_path)
    assert r.returncode == 2 and message in r.stderr.splitlines()[-1], r.stderr
    assert not (tmp_path / "o.png").exists()


def test_table_fields_reach_the_render(write, load):
    job = load(write("s.lua", scene("{spp = 4, seed = 3, sampler = 'stratified', filter = 'tent:1.5', "
                                    "lens = {type = 'thin', aperture = 0.2}, shutter = {0, 0.5}, max_depth = 2}")))[0]
    o = job.options
    assert (o["spp"], o["seed"], o["sampler"], str(o["filter"]), o["shutter"], o["max_depth"]) == \
        (4, 3, "stratified", "tent:1.5", (0.0, 0.5), 2)
    assert o["lens"] == {"type": "thin", "aperture": 0.2}
    cam = job.camera(12, 8, o["lens"])
    assert cam["focal_distance"] == 1.0 and cam["aperture"] == 0.2   # default: the view vector's length


def test_flags_override_table_fields(write, load):
    job = load(write("s.lua", scene("{spp = 4, seed = 3}")))[0]
    table = render_job(job, RenderSettings())
    assert table.spp == 4 and (table.layers["samples"] == 4).all()
    flag = render_job(job, RenderSettings(spp=2))
    assert flag.spp == 2 and (flag.layers["samples"] == 2).all()
    assert not np.array_equal(render_job(job, RenderSettings(seed=4)).image, table.image)
    assert np.array_equal(render_job(job, RenderSettings(seed=3)).image, table.image)


def test_a_static_scene_stays_sharp_with_the_shutter_open(write, load):
    # Rays now carry a time; nothing moves yet, so the picture is the closed-shutter one.
    job = load(write("s.lua", scene("{spp = 4}")))[0]
    still = render_job(job, RenderSettings())
    open_ = render_job(job, RenderSettings(shutter=(0.0, 1.0)))
    assert np.array_equal(still.image, open_.image)
