"""`rt info`: the image of an interrupted render says `partial` and the samples per pixel it
has (and those asked for); `--json` gives numbers as numbers, booleans as booleans and the
settings as an object."""
from __future__ import annotations

import dataclasses
import json
import math

import pytest

from raytracer import cli
from raytracer.imageio.metadata import provenance, read_metadata, typed

SCENE = """\
local root = gr.node('root')
root:add_child(gr.sphere('s'))
gr.render(root, 'out.png', 16, 12, {0, 0, 5}, {0, 0, -1}, {0, 1, 0}, 50, {0.1, 0.1, 0.1}, {}, {spp = 8})
"""


def _meta(**kw):
    return provenance(scene="s.lua", scene_hash="0123456789", width=16, height=12, spp=kw.pop("spp", 8), seed=3,
                      seconds=0.25, settings={"bounds": False, "options": {"spp": 8}}, animation={"frame": 2,
                      "time": 1 / 24, "frames": 3}, **kw)


def test_json_types():
    t = typed({**_meta(tiles=4), "rt.job_key": "1234"})
    assert t["spp"] == 8 and t["seed"] == 3 and t["frame"] == 2 and t["frames"] == 3 and t["tiles"] == 4
    assert t["render_time"] == 0.25 and t["time"] == pytest.approx(1 / 24)
    assert t["settings"] == {"bounds": False, "options": {"spp": 8}}
    assert t["size"] == "16x12" and t["version"] == "0.1.0" and t["scene_hash"] == "0123456789"
    assert t["job_key"] == "1234"            # a digest of digits stays text
    assert "partial" not in t                # only an interrupted render's image says it
    for k, v in t.items():
        assert type(v) is {"spp": int, "seed": int, "frame": int, "frames": int, "tiles": int, "render_time": float,
                           "time": float, "settings": dict}.get(k, str), k


def test_json_types_of_a_partial_image_and_of_odd_text():
    t = typed(_meta(spp=2, partial=True, spp_requested=8))
    assert (t["partial"], t["spp"], t["spp_requested"]) == (True, 2, 8)
    # edited by hand, or from another version: what does not parse stays text
    odd = typed({"rt.spp": "lots", "rt.partial": "maybe", "rt.settings": "{", "rt.render_time": "inf"})
    assert odd == {"spp": "lots", "partial": "maybe", "settings": "{", "render_time": "inf"}
    json.dumps(odd, allow_nan=False)


def test_an_interrupted_render_says_partial_in_rt_info(tmp_path, monkeypatch, capsys):
    """rt's own Ctrl-C path (the render stopped after its first pass of 4): exit 130, the
    image written, and its provenance says partial, 1 of the 8 samples. The real SIGINT is
    tests/test_interrupt_and_output.py's."""
    import raytracer.api  # noqa: F401  (imported first, so it keeps the real render_job patched below)
    import raytracer.driver as driver
    (tmp_path / "s.lua").write_text(SCENE)
    monkeypatch.chdir(tmp_path)
    real = driver.render_job

    def stopped_after_the_first_pass(job, settings, *a, **kw):
        result = real(job, dataclasses.replace(settings, spp=1), *a, **kw)
        return dataclasses.replace(result, spp=8, passes_done=1, passes_total=4, spp_done=1)

    monkeypatch.setattr(driver, "render_job", stopped_after_the_first_pass)
    assert cli.main(["s.lua", "-q"]) == 130
    assert "1 of 8 samples per pixel); wrote what was finished to out.png" in capsys.readouterr().err
    meta = read_metadata(tmp_path / "out.png")
    assert (meta["rt.partial"], meta["rt.spp"], meta["rt.spp_requested"]) == ("true", "1", "8")

    assert cli.main(["info", "out.png"]) == 0
    rows = dict(line.split(None, 1) for line in capsys.readouterr().out.splitlines())
    assert (rows["spp"], rows["partial"], rows["spp_requested"]) == ("1", "true", "8")
    keys = list(rows)
    assert keys.index("spp") + 1 == keys.index("partial") and keys.index("partial") + 1 == keys.index("spp_requested")

    assert cli.main(["info", "--json", "out.png"]) == 0
    j = json.loads(capsys.readouterr().out)
    assert (j["partial"], j["spp"], j["spp_requested"]) == (True, 1, 8)
    assert isinstance(j["render_time"], float) and math.isfinite(j["render_time"]) and j["seed"] == 0


def test_a_complete_render_is_not_partial(tmp_path, monkeypatch, capsys):
    (tmp_path / "s.lua").write_text(SCENE.replace("spp = 8", "spp = 2"))
    monkeypatch.chdir(tmp_path)
    assert cli.main(["s.lua", "-q"]) == 0
    assert cli.main(["info", "--json", "out.png"]) == 0
    j = json.loads(capsys.readouterr().out)
    assert j["spp"] == 2 and "partial" not in j and "spp_requested" not in j
    assert j["settings"]["options"] == {"spp": 2} and j["frame"] == 1 and j["frames"] == 1
