"""`rt batch`: manifests with per-job overrides, skipping up-to-date outputs by content hash
(scene files, the files they read, settings), resuming an interrupted batch; and `rt` with
several scenes or globs."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

import raytracer
from raytracer.batch.manifest import load_manifest
from raytracer.batch.runner import run_batch
from raytracer.errors import RtError

ROOT = Path(__file__).resolve().parent.parent

SCENE = """\
local lib = require('lib')
local root = gr.node('root')
local m = gr.mesh('ico', 'ico.obj')
m:set_material(gr.material(lib.colour, {0.3, 0.3, 0.3}, 20))
root:add_child(m)
gr.render(root, 'ico.png', 32, 24, {0, 0, 5}, {0, 0, -1}, {0, 1, 0}, 40, {0.3, 0.3, 0.3},
          {gr.light({2, 3, 5}, {0.9, 0.9, 0.9}, {1, 0, 0})})
"""
OTHER = """\
local s = gr.sphere('s')
s:set_material(gr.material({0.2, 0.5, 0.9}, {0.5, 0.5, 0.5}, 30))
gr.render(s, 'sphere.png', 20, 20, {0, 0, 5}, {0, 0, -1}, {0, 1, 0}, 40, {0.3, 0.3, 0.3},
          {gr.light({2, 3, 5}, {0.9, 0.9, 0.9}, {1, 0, 0})}, {spp = 2})
"""
MANIFEST = """\
[defaults]
size = "24x18"

[[job]]
name = "ico"
scene = "ico.lua"
output = "out/ico.png"

[[job]]
scene = "sphere.lua"
output = "out/sphere.png"
spp = 4
seed = 3

[[job]]
scene = "sphere.lua"
frames = "1-3"
output = "out/anim_%02d.png"
"""


@pytest.fixture
def project(write, tmp_path):
    write("lib.lua", "return {colour = {0.8, 0.4, 0.1}}\n")
    (tmp_path / "ico.obj").write_bytes((ROOT / "scenes" / "meshes" / "ico.obj").read_bytes())
    write("ico.lua", SCENE)
    write("sphere.lua", OTHER)
    return write("jobs.toml", MANIFEST)


def _run(manifest, **kw):
    lines = []
    summary = run_batch(load_manifest(manifest), say=lines.append, **kw)
    return summary, lines


def _rendered(summary) -> list[str]:
    return sorted(Path(o.file).name for o in summary.outputs if o.status == "rendered")


ALL = ["anim_01.png", "anim_02.png", "anim_03.png", "ico.png", "sphere.png"]


def test_batch_renders_every_job_with_its_overrides(project, tmp_path):
    summary, _ = _run(project)
    assert _rendered(summary) == ALL
    out = tmp_path / "out"
    png = np.asarray(Image.open(out / "sphere.png").convert("RGB"), dtype=np.int32)
    img = raytracer.render(tmp_path / "sphere.lua", size=(24, 18), spp=4, seed=3)
    assert np.array_equal(png, np.floor(np.clip(img, 0, 1) * 255 + 0.5).astype(np.int32))
    with Image.open(out / "anim_02.png") as im:
        assert (im.size, im.text["rt.frame"], im.text["rt.frames"]) == ((24, 18), "2", "3")
        assert im.text["rt.job"] == "sphere"
    state = json.loads((tmp_path / ".rt-cache" / "batch-state.json").read_text())
    assert len(state["units"]) == 5


def test_second_run_skips_everything(project):
    _run(project)
    summary, lines = _run(project)
    assert _rendered(summary) == [] and summary.skipped_units == 5
    assert all(line.endswith(": up to date") for line in lines)


def test_an_edit_re_renders_only_what_depends_on_it(project, tmp_path):
    _run(project)
    (tmp_path / "lib.lua").write_text("return {colour = {0.1, 0.8, 0.1}}\n")     # a Lua module
    assert _rendered(_run(project)[0]) == ["ico.png"]
    obj = tmp_path / "ico.obj"                                                  # a mesh
    obj.write_text(obj.read_text() + "\n# edited\n")
    assert _rendered(_run(project)[0]) == ["ico.png"]
    (tmp_path / "sphere.lua").write_text(OTHER.replace("0.2, 0.5, 0.9", "0.9, 0.5, 0.2"))   # the script
    assert _rendered(_run(project)[0]) == ["anim_01.png", "anim_02.png", "anim_03.png", "sphere.png"]
    project.write_text(MANIFEST.replace("seed = 3", "seed = 4"))                # a setting
    assert _rendered(_run(project)[0]) == ["sphere.png"]
    (tmp_path / "out" / "anim_02.png").unlink()                                 # a deleted output
    assert _rendered(_run(project)[0]) == ["anim_02.png"]
    Image.new("RGB", (24, 18)).save(tmp_path / "out" / "ico.png")               # an overwritten output
    assert _rendered(_run(project)[0]) == ["ico.png"]
    assert _rendered(_run(project, force=True)[0]) == ALL
    # Superseded entries are dropped: one per unit is left.
    assert len(json.loads((tmp_path / ".rt-cache" / "batch-state.json").read_text())["units"]) == 5


def test_an_interrupted_batch_resumes(project, tmp_path, monkeypatch):
    from raytracer.batch import runner
    real = runner.render_unit
    done = []

    def interrupt_third(spec):
        if len(done) == 2:
            raise KeyboardInterrupt
        done.append(spec)
        return real(spec)

    monkeypatch.setattr(runner, "render_unit", interrupt_third)
    with pytest.raises(KeyboardInterrupt):
        _run(project)
    monkeypatch.setattr(runner, "render_unit", real)
    summary, _ = _run(project)
    assert summary.skipped_units == 2 and summary.rendered_units == 3
    assert sorted(Path(o.file).name for o in summary.outputs) == ALL


@pytest.mark.slow
def test_rt_batch_command(project, tmp_path, run_rt):
    first = run_rt("batch", project, cwd=tmp_path)
    assert first.returncode == 0, first.stderr
    assert first.stdout.splitlines()[-1].startswith("rt batch: 5 rendered, 0 up to date")
    again = run_rt("batch", project, cwd=tmp_path)
    assert again.stdout.splitlines()[-1].startswith("rt batch: 0 rendered, 5 up to date")


@pytest.mark.parametrize("text,line,message", [
    ("[[job]]\nscene = 'ico.lua'\nsp = 4\n", 3, "job 1: unknown field 'sp' (did you mean 'spp'?)"),
    ("[[job]]\nscene = 'ico.lua'\n\n[[job]]\nscene = 'sphere.lua'\nspp = 0\n", 6,
     "job 2: spp: a whole number >= 1 expected, got 0"),
    ("[[job]]\nscene = 'nope.lua'\n", 2, "job 1: scene 'nope.lua' not found"),
    ("[[job]]\nscene = 'ico.lua'\nsize = '12by3'\n", 3, "job 1: size: 'WIDTHxHEIGHT' like '512x384' expected"),
    ("[[job]]\nscene = 'ico.lua'\nframes = '1-5'\noutput = 'a.png'\n", 4,
     "job 1: output: with several frames the name needs the frame number as %04d"),
    ("[defaults]\nscene = 'ico.lua'\n", 2, "defaults: 'scene' belongs in a [[job]], not in [defaults]"),
    ("[[job]]\nscene = 'ico.lua'\nspp = \n", 3, "not valid TOML: "),
    ("[[jobs]]\nscene = 'ico.lua'\n", 1, "'jobs' (did you mean 'job'?)"),
    ("[defaults]\nspp = 2\n", 1, "no jobs: at least one [[job]] table with a scene expected"),
    ("[[job]]\nscene = 'ico.lua'\noutput = 'a.png'\n[[job]]\nscene = 'sphere.lua'\noutput = 'a.png'\n", 6,
     "job 2: output 'a.png' is job 1's too; each job needs its own output"),
])
def test_manifest_errors_name_the_line(project, tmp_path, run_rt, text, line, message):
    bad = tmp_path / "bad.toml"
    bad.write_text(text)
    with pytest.raises(RtError) as e:
        load_manifest(bad)
    assert (e.value.path, e.value.line) == (str(bad), line) and message in e.value.message, str(e.value)
    proc = run_rt("batch", bad, cwd=tmp_path)
    assert proc.returncode == 2 and proc.stderr.startswith(f"{bad}:{line}: ")
    assert proc.stderr.count("\n") == 1 and "Traceback" not in proc.stderr


@pytest.mark.slow
def test_several_scenes_and_globs(project, tmp_path, run_rt):
    proc = run_rt("[is]*.lua", "--size", "8x6", "-o", "many/{scene}.png", "-q", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr   # -o's folder is made (tests/test_output_folders.py)
    assert sorted(p.name for p in (tmp_path / "many").iterdir()) == ["ico.png", "sphere.png"]
    # without -o each writes the name its script gives
    proc = run_rt("ico.lua", "sphere.lua", "--size", "8x6", "-q", cwd=tmp_path)
    assert proc.returncode == 0 and (tmp_path / "ico.png").is_file() and (tmp_path / "sphere.png").is_file()


@pytest.mark.slow
def test_several_scenes_need_scene_in_the_output_name(project, tmp_path, run_rt):
    proc = run_rt("ico.lua", "sphere.lua", "-o", "x.png", cwd=tmp_path)
    assert proc.returncode == 2 and "with 2 scenes the name must contain {scene}" in proc.stderr
    proc = run_rt("nomatch*.lua", cwd=tmp_path)
    assert proc.returncode == 2 and proc.stderr.strip() == "nomatch*.lua: no scene file matches"


# A mirror sphere at 1600x1200 and 256 spp: tens of seconds, so Ctrl-C lands in the render.
SLOW = """\
local s = gr.sphere('s')
s:set_material(gr.material({0.8, 0.8, 0.8}, {0.5, 0.5, 0.5}, 30, 0.5))
gr.render(s, 'slow.png', 1600, 1200, {0, 0, 4}, {0, 0, -1}, {0, 1, 0}, 50, {0.2, 0.2, 0.2},
          {gr.light({0, 10, 10}, {1, 1, 1}, {1, 0, 0})}, {spp = 256})
"""


@pytest.mark.slow
def test_ctrl_c_stops_a_batch_keeping_what_was_finished(project, tmp_path):
    """SIGINT while the second job renders: exit 130, the first image written and recorded,
    no half-finished second image."""
    import signal
    import subprocess
    import sys
    import time
    (tmp_path / "slow.lua").write_text(SLOW)
    manifest = tmp_path / "two.toml"
    manifest.write_text('[[job]]\nscene = "sphere.lua"\noutput = "out/quick.png"\n\n'
                        '[[job]]\nscene = "slow.lua"\noutput = "out/slow.png"\n')
    proc = subprocess.Popen([sys.executable, "-m", "raytracer", "batch", str(manifest)], cwd=tmp_path,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert proc.stdout.readline().startswith(f"{tmp_path / 'out' / 'quick.png'}: 20x20")
    time.sleep(0.5)   # into the slow render (tens of seconds in all)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert err.strip().splitlines()[-1].startswith("rt batch: interrupted; the images finished so far are written")
    assert "Traceback" not in err
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == ["quick.png"]
    state = json.loads((tmp_path / ".rt-cache" / "batch-state.json").read_text())
    assert [o["file"] for u in state["units"].values() for o in u["outputs"]] == [str(tmp_path / "out" / "quick.png")]


@pytest.mark.slow
def test_batch_and_the_api_write_the_tone_curve_and_layers_rt_writes(tmp_path, run_rt):
    """A scene asking for the sRGB curve and exposure in its options table gets the same PNG
    pixels from `rt`, `rt batch` and raytracer.render(output=); an EXR from a batch carries
    the AOV layers, as one from `rt` does."""
    import OpenEXR

    (tmp_path / "toned.lua").write_text(
        "local s = gr.sphere('s')\n"
        "s:set_material(gr.material({0.7, 0.5, 0.3}, {0.3, 0.3, 0.3}, 20))\n"
        "gr.render(s, 'toned.png', 24, 16, {0, 0, 4}, {0, 0, -1}, {0, 1, 0}, 50, {0.2, 0.2, 0.2},\n"
        "          {gr.light({2, 3, 4}, {0.9, 0.9, 0.9}, {1, 0, 0})}, {tonemap = 'srgb', exposure = 0.5})\n")
    (tmp_path / "jobs.toml").write_text('[[job]]\nscene = "toned.lua"\noutput = "batch.png"\n\n'
                                        '[[job]]\nscene = "toned.lua"\noutput = "batch.exr"\n')
    run_rt(tmp_path / "toned.lua", "-o", tmp_path / "cli.png", cwd=tmp_path)
    run_rt("batch", tmp_path / "jobs.toml", cwd=tmp_path)
    raytracer.render(tmp_path / "toned.lua", output=tmp_path / "api.png")
    cli, batch, api = (np.asarray(Image.open(tmp_path / n)) for n in ("cli.png", "batch.png", "api.png"))
    np.testing.assert_array_equal(batch, cli)
    np.testing.assert_array_equal(api, cli)
    linear = raytracer.render(tmp_path / "toned.lua")
    assert (cli.astype(float) / 255).mean() > linear.clip(0, 1).mean() + 0.1   # the curve and exposure brighten
    with OpenEXR.File(str(tmp_path / "batch.exr")) as f:
        assert {"albedo", "normal", "depth", "samples"} <= set(f.parts[0].channels)


@pytest.mark.slow
def test_manifest_render_options_match_the_rt_flags(tmp_path, run_rt):
    """A job's render options (filter, lens, tone curve, ...) give the image the same flags
    give `rt`; a bad value is one line naming the manifest line, in the flag's words."""
    (tmp_path / "s.lua").write_text(
        "local s = gr.sphere('s')\n"
        "gr.render(s, 's.png', 24, 16, {0, 0, 4}, {0, 0, -1}, {0, 1, 0}, 50, {0.3, 0.3, 0.3},\n"
        "          {gr.light({2, 3, 4}, {0.9, 0.9, 0.9}, {1, 0, 0})})\n")
    (tmp_path / "jobs.toml").write_text(
        '[[job]]\nscene = "s.lua"\noutput = "batch.png"\nspp = 8\nfilter = "mitchell:1.5"\n'
        'tonemap = "filmic"\nexposure = 1\nlens = "thin"\naperture = 0.3\nfocal_distance = 3\n'
        'shutter = [0, 1]\n')
    run_rt(tmp_path / "s.lua", "-o", tmp_path / "cli.png", "--spp", 8, "--filter", "mitchell:1.5", "--tonemap",
           "filmic", "--exposure", 1, "--lens", "thin", "--aperture", 0.3, "--focal-distance", 3,
           "--shutter", "0,1", cwd=tmp_path)
    proc = run_rt("batch", tmp_path / "jobs.toml", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    cli, batch = (np.asarray(Image.open(tmp_path / n)) for n in ("cli.png", "batch.png"))
    np.testing.assert_array_equal(batch, cli)
    (tmp_path / "bad.toml").write_text('[[job]]\nscene = "s.lua"\noutput = "x.png"\n\nfilter = "mitchel"\n')
    bad = run_rt("batch", tmp_path / "bad.toml", cwd=tmp_path)
    assert bad.returncode == 2
    line = bad.stderr.strip()
    assert line.startswith(f"{tmp_path / 'bad.toml'}:5: job 1: filter:") and "mitchel" in line, line
    assert "\n" not in line and "Traceback" not in bad.stderr
