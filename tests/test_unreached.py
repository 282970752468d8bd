"""Issue 15, item 7: geometry nodes that no gr.render root reaches get one warning per
script run (a SceneWarning at the first one's file:line: how many, the first one's name),
not an error; transforms and materials do not count, and neither do nodes reached through
instancing or as CSG operands."""
from __future__ import annotations

import subprocess
import sys
import warnings

import pytest

from raytracer.errors import SceneWarning

RENDER = "gr.render(root, 'x.png', 4, 4, {0, 0, 5}, {0, 0, -1}, {0, 1, 0}, 50, {0, 0, 0}, {})"


def scene_warnings(write, load, text: str) -> list[warnings.WarningMessage]:
    path = write("scene.lua", text)
    with warnings.catch_warnings(record=True) as got:
        warnings.simplefilter("always")
        load(path)
    return [w for w in got if issubclass(w.category, SceneWarning)]


def test_one_forgotten_node(write, load):
    got = scene_warnings(write, load, f"root = gr.node('root')\nlocal s = gr.sphere('s')\nball = gr.sphere('ball')\n"
                                      f"root:add_child(s)\n{RENDER}\n")
    assert len(got) == 1
    w = got[0]
    assert w.filename.endswith("scene.lua") and w.lineno == 3
    assert str(w.message) == ("the geometry node 'ball' made here is not drawn: no gr.render root reaches it "
                              "(a missing add_child?)")


def test_count_and_first(write, load):
    got = scene_warnings(write, load, f"""\
        root = gr.node('root')
        local group = gr.node('group')       -- a transform: not counted
        local m = gr.material({{1, 0, 0}}, {{0, 0, 0}}, 10)
        local a = gr.cube('a')
        local b = gr.mesh('b', 'tri.obj')
        local c = gr.union('c', gr.sphere('c1'), gr.sphere('c2'))
        group:add_child(a)                   -- under a node that is never rendered
        {RENDER}
    """.replace("tri.obj", str(write("tri.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"))))
    assert len(got) == 1
    assert got[0].lineno == 4
    assert str(got[0].message).startswith("3 geometry nodes are not drawn: no gr.render root reaches them")
    assert str(got[0].message).endswith("the first, 'a', is made here")


def test_everything_reachable_no_warning(write, load):
    assert scene_warnings(write, load, f"""\
        root = gr.node('root')
        local arm = gr.node('arm')
        local hand = gr.sphere('hand')
        arm:add_child(hand)
        local left, right = gr.node('left'), gr.node('right')
        left:add_child(arm)                  -- instancing: arm under two parents
        right:add_child(arm)
        root:add_child(left)
        root:add_child(right)
        local cut = gr.difference(gr.cube('box'), gr.sphere('hole'))   -- operands are part of cut
        root:add_child(cut)
        local unused = gr.node('unused')     -- a plain node that holds no geometry
        local m = gr.material({{1, 0, 0}}, {{0, 0, 0}}, 10)
        {RENDER}
    """) == []


def test_reached_by_any_render_once_per_run(write, load):
    got = scene_warnings(write, load, f"""\
        root = gr.node('root')
        local first = gr.sphere('first')
        root:add_child(first)
        {RENDER}
        root = gr.node('root2')              -- the second render no longer has 'first': still drawn once
        local late = gr.sphere('late')
        {RENDER}
        root:add_child(late)                 -- after the last render: never drawn
    """)
    assert len(got) == 1 and got[0].lineno == 6 and "'late'" in str(got[0].message)


def test_error_wins_over_warning(write, load):
    from raytracer.errors import RtError
    path = write("bad.lua", "root = gr.node('root')\nlocal s = gr.sphere('s')\ns:rotate('w', 1)\n" + RENDER + "\n")
    with warnings.catch_warnings(record=True) as got, pytest.raises(RtError):
        warnings.simplefilter("always")
        load(path)
    assert not [w for w in got if issubclass(w.category, SceneWarning)]


@pytest.mark.slow
def test_cli_prints_one_line_also_with_quiet(write, tmp_path):
    path = write("lonely.lua", f"root = gr.node('root')\nlocal s = gr.sphere('s')\n{RENDER}\n{RENDER}\n")
    for flags in ([], ["-q"]):
        r = subprocess.run([sys.executable, "-m", "raytracer", str(path), *flags], cwd=tmp_path,
                           capture_output=True, text=True)
        assert r.returncode == 0, r.stderr
        lines = [ln for ln in r.stderr.splitlines() if "warning" in ln]
        assert lines == [f"{path}:2: warning: the geometry node 's' made here is not drawn: no gr.render root "
                         "reaches it (a missing add_child?)"], r.stderr
    assert (tmp_path / "x.png").is_file()


@pytest.mark.slow
def test_cli_animation_warns_once(write, tmp_path):
    path = write("anim.lua", f"root = gr.node('root')\nlocal s = gr.sphere('s')\n{RENDER}\n")
    r = subprocess.run([sys.executable, "-m", "raytracer", str(path), "-q", "--frames", "1-3", "-o", "f%d.png"],
                       cwd=tmp_path, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert sum("warning" in ln for ln in r.stderr.splitlines()) == 1, r.stderr


@pytest.mark.slow
def test_bundled_scenes_draw_all_they_make(load):
    """No scene rt ships warns (docs/*.md's scenes are checked by tests/test_docs.py)."""
    from pathlib import Path
    root = Path(__file__).resolve().parents[1] / "scenes"
    scenes = sorted(p for p in root.rglob("*.lua") if "lib" not in p.relative_to(root).parts[:-1])  # lib/: modules
    assert scenes
    for scene in scenes:
        with warnings.catch_warnings(record=True) as got:
            warnings.simplefilter("always")
            load(scene)
        assert not [w for w in got if issubclass(w.category, SceneWarning)], scene
