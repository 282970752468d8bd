"""The render settings' schema (_core.render_settings, ext/integrators/settings.h) against
what rt does: every setting is a field of gr.render's options table and an `rt` flag (and a
batch manifest field), the driver's defaults are the schema's, the bounds are refused with
the messages the schema's words make, and _core.IntegratorOptions falls back on the
integrators' own defaults."""
from __future__ import annotations

import dataclasses
import re
from pathlib import Path

import numpy as np
import pytest

from raytracer import _core, cli, options, settings
from raytracer.batch import manifest
from raytracer.driver import RenderSettings, Resolved, resolve
from raytracer.errors import SceneError
from raytracer.imageio.write import TONEMAPS
from raytracer.sampling.filters import parse_filter

DOCS = Path(__file__).resolve().parent.parent / "docs"
S = settings.SETTINGS
T = _core.SettingType
SCENE = ('root = gr.node("root")\ns = gr.nh_sphere("s", {0, 0, -5}, 1)\nroot:add_child(s)\n'
         'gr.render(root, "o.png", 12, 8, {0, 0, 0}, {0, 0, -1}, {0, 1, 0}, 40, {0.3, 0.3, 0.3}, {}, OPTS)\n')


def lua(s, v) -> str:
    """Setting s's value v as a script writes it."""
    if s.type in (T.choice, T.filter):
        return f"'{v}'"
    if s.type == T.background:
        top, bottom = (", ".join(map(repr, c)) for c in v)
        return f"{{top = {{{top}}}, bottom = {{{bottom}}}}}"
    if s.type == T.interval:
        return f"{{{v[0]!r}, {v[1]!r}}}"
    if s.type == T.boolean:
        return "true" if v else "false"
    return repr(v)


def flag_error(capsys, *argv) -> str:
    with pytest.raises(SystemExit):
        cli.parser().parse_args(["s.lua", *argv])
    return capsys.readouterr().err.strip().splitlines()[-1]


def test_the_schema_is_complete():
    assert list(S)[:3] == ["spp", "seed", "max_depth"]
    for s in [*S.values(), *settings.LENS.values()]:
        assert s.doc and "\n" not in s.doc, s.name
        assert set(s.defaults) == set(_core.IntegratorKind.__members__)
        if s.type in (T.choice, T.filter):
            assert s.choices and all(v in s.choices for v in s.defaults.values() if v is not None), s.name
    assert S["tonemap"].choices == TONEMAPS == tuple(_core.ToneMap.__members__)
    assert S["integrator"].choices == tuple(_core.IntegratorKind.__members__)
    assert S["sampler"].choices == tuple(_core.SamplerKind.__members__)
    assert settings.LENS["type"].choices == tuple(_core.LensType.__members__)
    assert S["filter"].choices == tuple(_core.filter_radius)
    assert S["max_depth"].defaults == {"whitted": 5, "path": 16, "photon": 16, "bdpt": 16, "mlt": 16, "radiosity": 5}
    assert S["tonemap"].defaults == {"whitted": "clamp", "path": "srgb", "photon": "srgb", "bdpt": "srgb",
                                     "mlt": "srgb", "radiosity": "srgb"}


def test_every_setting_is_a_field_of_the_options_table(write, load):
    given = {name: s.default for name, s in S.items() if s.type not in (T.table, T.medium)}   # a medium: test_media.py
    table = ", ".join(f"{n} = {lua(S[n], v)}" for n, v in given.items())
    lens = {n: s.default for n, s in settings.LENS.items() if s.default is not None}
    lens_table = ", ".join(f"{n} = {lua(settings.LENS[n], v)}" for n, v in lens.items())
    job = load(write("s.lua", SCENE.replace("OPTS", f"{{{table}, lens = {{{lens_table}}}}}")))[0]
    given["filter"] = parse_filter(given["filter"])
    assert job.options == {**given, "lens": lens}


def test_every_setting_is_a_flag_and_a_manifest_field():
    flags = {o for a in cli.parser()._actions for o in a.option_strings}
    types = options.render_option_types()
    for flag in settings.flags():
        assert "--" + flag.replace("_", "-") in flags, flag
        assert flag in manifest.JOB_FIELDS, flag
        assert flag in types
    # All but the lens (its fields have flags), the medium (a gr.medium has no text form) and
    # the tables set in the script: npr (a table of tables), BDPT's debugging strategy, MLT's (--spp gives its
    # mutations) and radiosity's (--radiosity-file names where its solution is kept).
    assert set(settings.flags()) == {*[n for n in S if n not in ("lens", "medium", "npr", "mlt", "radiosity", "bdpt")],
                                     *[s.flag for s in settings.LENS.values()]}


@pytest.mark.parametrize("integrator", list(_core.IntegratorKind.__members__))
def test_the_driver_applies_the_schema_defaults(write, load, integrator):
    job = load(write("s.lua", SCENE.replace("OPTS", f"{{integrator = '{integrator}'}}")))[0]
    r = resolve(job, RenderSettings(spp=1000))   # min_spp is at most spp
    for name, s in S.items():
        want = s.defaults[integrator]
        if name in ("spp", "integrator"):   # the ones given
            want = {"spp": 1000, "integrator": integrator}[name]
        elif s.type == T.filter:
            want = parse_filter(want)
        elif s.type == T.table:
            want = {} if name in ("lens", "mlt", "radiosity", "bdpt") else None   # npr: none unless the script asks
        assert getattr(r, name) == want, name
    cam = job.camera(12, 8, r.lens)
    assert (cam["lens"], cam["aperture"], cam["fov"]) == (_core.LensType.pinhole, 0.0, 180.0)
    assert {f.name for f in dataclasses.fields(Resolved)} == {"width", "height", *S}


def _below(s):
    """A value the bounds refuse: the minimum itself when it is excluded, else one less."""
    return s.minimum if s.minimum_exclusive else s.minimum - 1


BOUNDED = [(n, s) for n, s in S.items() if s.minimum is not None] + \
          [(f"lens.{n}", s) for n, s in settings.LENS.items() if s.minimum is not None]


@pytest.mark.parametrize("name, s", BOUNDED, ids=[n for n, _ in BOUNDED])
def test_values_below_the_minimum_are_refused_by_the_table_and_the_flag(write, load, capsys, name, s):
    x = _below(s)
    field = name.split(".")[-1]
    table = f"{{lens = {{{field} = {x}}}}}" if name.startswith("lens.") else f"{{{name} = {x}}}"
    with pytest.raises(SceneError) as e:
        load(write("s.lua", SCENE.replace("OPTS", table)))
    if s.type == T.integer:
        assert f"options.{name}: number >= {s.minimum} expected, got {x}" in str(e.value)
        assert flag_error(capsys, f"--{s.flag.replace('_', '-')}", str(x)).endswith(
            f"expected a whole number >= {s.minimum}, got '{x}'")
    else:
        assert f"options.{name}: {s.noun} {settings.bounds(s)} expected, got {x:g}" in str(e.value)
        said = s.noun if s.maximum is not None else "a number"
        assert flag_error(capsys, f"--{s.flag.replace('_', '-')}", str(x)).endswith(
            f"expected {said} {settings.bounds(s)}, got '{x}'")


def test_values_above_the_maximum_are_refused(write, load, capsys):
    # The options table refuses it where it is given; the driver again for a caller that
    # hands RenderSettings to render_job directly.
    with pytest.raises(SceneError, match=f"photons: at most {S['photons'].maximum:.0f} expected, got 1000000000"):
        load(write("s.lua", SCENE.replace("OPTS", "{photons = 1e9}")))
    job = load(write("ok.lua", SCENE.replace("OPTS", "{}")))[0]
    with pytest.raises(SceneError, match=f"photons: at most {S['photons'].maximum} expected, got 1000000000"):
        resolve(job, RenderSettings(photons=1000000000))
    fov = settings.LENS["fov"]
    assert flag_error(capsys, "--fov", "400").endswith("expected degrees above 0 and at most 360, got '400'")
    with pytest.raises(SceneError, match="options.lens.fov: degrees above 0 and at most 360 expected, got 400"):
        load(write("f.lua", SCENE.replace("OPTS", f"{{lens = {{fov = {fov.maximum + 40:g}}}}}")))


@pytest.mark.parametrize("name", [n for n, s in S.items() if s.type == T.choice])
def test_choices_are_the_enums_names(write, load, capsys, name):
    s = S[name]
    for c in s.choices:
        assert load(write(f"{c}.lua", SCENE.replace("OPTS", f"{{{name} = '{c}'}}")))[0].options[name] == c
        assert getattr(cli.parser().parse_args(["s.lua", f"--{name}", c]), name) == c
    assert flag_error(capsys, f"--{name}", "nope").endswith(f"expected one of {', '.join(s.choices)}, got 'nope'")


def test_the_docs_list_every_setting_with_its_default():
    table = (DOCS / "gr-api.md").read_text(encoding="utf-8")
    flags = (DOCS / "cli.md").read_text(encoding="utf-8")
    for name, s in S.items():
        row = re.search(rf"^\| `{name}` \|(.*)$", table, re.M)
        assert row, f"docs/gr-api.md's options table has no row for {name}"
        default = row.group(1).split("|")[1]
        for v in set(s.defaults.values()) if s.type in (T.integer, T.number, T.choice, T.filter) else ():
            assert (f"'{v}'" if isinstance(v, str) and s.type == T.choice else f"{v:g}" if isinstance(v, float)
                    else str(v)) in default, (name, v, default)
    for flag in settings.flags():
        assert re.search(rf"^\| `--{flag.replace('_', '-')}[ `]", flags, re.M), f"docs/cli.md has no row for --{flag}"


def _ray(options, kind="whitted"):
    scene = _core.Scene()
    scene.commit()
    cam = {"eye": [0, 0, 0], "view": [0, 0, -1], "up": [0, 1, 0], "fovy": 30.0, "width": 1, "height": 1}
    probe = _core.testing.render_whitted if kind == "whitted" else _core.testing.render_path
    return probe(scene, cam, np.array([[0.5, 0.5]], np.float32), options)[0]


def test_integrator_options_are_typed_fields_with_the_integrators_defaults():
    o = _core.IntegratorOptions(background_top=(1, 0.5, 0.25), seed=3)
    assert o.background_top == (1.0, 0.5, 0.25) and o.seed == 3 and o.max_depth is None
    assert o.photon_k == S["photon_k"].default and o.sampler == _core.SamplerKind[S["sampler"].default]
    with pytest.raises(AttributeError):
        _core.IntegratorOptions(max_dpeth=3)
    with pytest.raises(TypeError):
        _core.testing.render_whitted(_core.Scene(), {}, np.zeros((1, 2), np.float32), {"max_depth": 5})
    # An empty scene shows the background: the gradient's value halfway up, under both.
    o = _core.IntegratorOptions(background_top=(1, 1, 1), background_bottom=(0, 0, 0))
    for kind in ("whitted", "path"):
        assert _ray(o, kind)[0] == pytest.approx([0.5, 0.5, 0.5], abs=1e-6)
