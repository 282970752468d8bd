"""The errors that tell a user what to do (issue 13, "Also"): a missing asset names every
place looked for, as absolute paths, and the way out (run from the folder the scene
expects, or --asset-path); an up vector along the view says the view is a direction and
suggests an up across it."""
from __future__ import annotations

import subprocess
import sys

import pytest

from raytracer.errors import SceneError
from raytracer.lua.gr import across

CAMERA = "gr.render(root, 'o.png', 8, 8, {{0, 0, 5}}, {view}, {up}, 50, {{0.1, 0.1, 0.1}}, {{}})\n"


def scene_text(body: str, view="{0, 0, -1}", up="{0, 1, 0}") -> str:
    return "root = gr.node('root')\n" + body + CAMERA.format(view=view, up=up)


def test_a_missing_obj_names_each_place_and_the_asset_path(write, load, tmp_path):
    path = write("s.lua", scene_text("m = gr.mesh('cow', 'Assets/cow.obj'); root:add_child(m)\n"))
    with pytest.raises(SceneError) as e:
        load(path)
    msg = str(e.value)
    assert f"looked for {tmp_path / 'Assets' / 'cow.obj'}" in msg
    assert "run rt from the folder the scene expects its files in, or add that folder with --asset-path DIR" in msg
    assert "\n" not in msg


def test_the_asset_path_is_listed_where_it_was_searched(tmp_path):
    (tmp_path / "scn").mkdir()
    (tmp_path / "lib").mkdir()
    (tmp_path / "scn" / "s.lua").write_text(scene_text("m = gr.mesh('cow', 'cow.obj'); root:add_child(m)\n"))
    p = subprocess.run([sys.executable, "-m", "raytracer", "scn/s.lua", "-o", "o.png", "--asset-path", "lib"],
                       cwd=tmp_path, capture_output=True, text=True)
    assert p.returncode != 0
    line = p.stderr.strip()
    assert "\n" not in line and "Traceback" not in line
    for place in (tmp_path / "scn" / "cow.obj", tmp_path / "cow.obj", tmp_path / "lib" / "cow.obj"):
        assert str(place) in line


def test_a_missing_image_says_the_same(write, load, tmp_path):
    path = write("s.lua", scene_text("t = gr.texture('Assets/wood.png')\n"))
    with pytest.raises(SceneError, match=r"cannot find image file 'Assets/wood.png' \(looked for .*--asset-path DIR"):
        load(path)


def test_an_up_along_the_view_says_what_to_do(write, load):
    path = write("s.lua", scene_text("", view="{0, -1, 0}", up="{0, 1, 0}"))
    with pytest.raises(SceneError) as e:
        load(path)
    msg = str(e.value)
    assert "got {0, 1, 0} along the view {0, -1, 0}" in msg
    assert "not a point; give an up across it, such as {0, 0, -1}" in msg


@pytest.mark.parametrize("view", [(0, -1, 0), (0, 1, 0), (0, 0, -1), (0, 0, 3), (1, 0, 0), (0.3, -5, 0.1)])
def test_the_suggested_up_is_across_the_view(view):
    up = [int(x) for x in across(view).strip("{}").split(",")]
    n = sum(x * x for x in view) ** 0.5
    assert abs(sum(a * b for a, b in zip(up, view))) < 0.9 * n


def test_a_zero_view_says_it_is_a_direction(write, load):
    path = write("s.lua", scene_text("", view="{0, 0, 0}"))
    with pytest.raises(SceneError, match=r"not the point it looks at"):
        load(path)
