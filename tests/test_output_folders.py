"""`-o` (and --preview, render(output=)) into folders that do not exist: rt makes them, as
`rt batch` does, when the image is written; a folder that cannot be made (a file in the way,
no permission) is one line `rt: cannot write ...` with exit 2, before anything renders. A
script's own output names are not given folders (docs/cli.md, "Output")."""
from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

from raytracer.errors import RtError
from raytracer.imageio import write as imagewrite

SCENE = """\
local root = gr.node('root')
local s = gr.sphere('s')
s:set_material(gr.material({0.8, 0.2, 0.2}, {0, 0, 0}, 1))
root:add_child(s)
local l = gr.light({0, 5, 5}, {1, 1, 1}, {1, 0, 0})
gr.render(root, 'out.png', 8, 6, {0, 0, 5}, {0, 0, -1}, {0, 1, 0}, 50, {0.1, 0.1, 0.1}, {l})
"""
ANIMATED = SCENE.replace("s:set_material", "s:translate(frame * 0.1, 0, 0)\ns:set_material")


def files_under(folder: Path) -> list[str]:
    return sorted(str(p.relative_to(folder)) for p in folder.rglob("*"))


@pytest.fixture
def project(tmp_path):
    (tmp_path / "a.lua").write_text(SCENE)
    (tmp_path / "b.lua").write_text(SCENE)
    (tmp_path / "spin.lua").write_text(ANIMATED)
    return tmp_path


def test_a_single_render_makes_the_folders(project, run_rt):
    r = run_rt("a.lua", "-o", "new/deeper/a.png", cwd=project)
    assert r.returncode == 0, r.stderr
    assert r.stdout.startswith("new/deeper/a.png: 8x6, ")
    assert files_under(project / "new") == ["deeper", "deeper/a.png"]   # no temporary file left
    from PIL import Image
    with Image.open(project / "new/deeper/a.png") as im:
        assert im.size == (8, 6)


def test_a_glob_makes_the_folder_once_for_every_scene(project, run_rt):
    r = run_rt("[ab].lua", "-o", "out/{scene}.png", "-q", cwd=project)
    assert r.returncode == 0 and r.stderr == "", r.stderr
    assert files_under(project / "out") == ["a.png", "b.png"]


def test_an_animation_makes_the_folder(project, run_rt):
    r = run_rt("spin.lua", "--frames", "1-2", "-o", "frames/take1/f_%04d.png", "-q", cwd=project)
    assert r.returncode == 0, r.stderr
    assert files_under(project / "frames") == ["take1", "take1/f_0001.png", "take1/f_0002.png"]


def test_the_preview_folder_is_made_too(project, run_rt):
    r = run_rt("a.lua", "--spp", "4", "-o", "final/a.exr", "--preview", "peek/a.png", "--preview-every", "0.001",
               "-q", cwd=project)
    assert r.returncode == 0, r.stderr
    assert (project / "final/a.exr").is_file() and (project / "peek/a.png").is_file()


@pytest.mark.parametrize("output, message", [
    ("afile/x.png", "rt: cannot write 'afile/x.png': 'afile' is a file, not a folder"),
    ("afile/sub/x.png", "rt: cannot write 'afile/sub/x.png': cannot make the folder 'afile/sub': "
                        "'afile' is a file, not a folder"),
])
def test_a_file_in_the_way_is_one_line_and_nothing_is_made(project, run_rt, output, message):
    (project / "afile").write_text("not a folder")
    before = files_under(project)
    r = run_rt("a.lua", "-o", output, cwd=project)
    assert r.returncode == 2 and r.stderr == message + "\n" and r.stdout == ""
    assert files_under(project) == before


def test_a_blocked_folder_in_a_glob_stops_at_its_scene(project, run_rt):
    # the second scene's folder is blocked: the first scene renders, then rt stops there
    (project / "blocked-b").write_text("")
    r = run_rt("[ab].lua", "-o", "blocked-{scene}/x.png", "-q", cwd=project)
    assert r.returncode == 2
    assert r.stderr == "rt: cannot write 'blocked-b/x.png': 'blocked-b' is a file, not a folder\n"
    assert files_under(project / "blocked-a") == ["x.png"]


def test_a_scripts_own_name_gets_no_folder(project, run_rt):
    (project / "sub.lua").write_text(SCENE.replace("'out.png'", "'made/by/script.png'"))
    r = run_rt("sub.lua", cwd=project)
    assert r.returncode == 2
    assert r.stderr == ("sub.lua:6: gr.render: cannot write 'made/by/script.png': "
                        "the folder 'made/by' does not exist\n")
    assert not (project / "made").exists()


def test_render_output_makes_the_folders(project):
    import raytracer
    img = raytracer.render(str(project / "a.lua"), output=project / "api/out/a.png")
    assert img.shape == (6, 8, 3) and (project / "api/out/a.png").is_file()


# -- permissions: rt's tests run as root here, where every folder is writable, so these fake
# -- the refusal the kernel gives other users (and the last one runs only when not root).
def test_an_unwritable_ancestor_is_refused_before_rendering(tmp_path, monkeypatch):
    monkeypatch.setattr(imagewrite.os, "access", lambda p, mode: Path(p) != tmp_path)
    with pytest.raises(RtError) as e:
        imagewrite.check_writable(tmp_path / "new" / "x.png", make_folders=True)
    assert str(e.value) == (f"cannot write '{tmp_path}/new/x.png': cannot make the folder '{tmp_path}/new': "
                            f"the folder '{tmp_path}' is not writable")
    assert e.value.path is None   # rt prints it as `rt: cannot write ...`


def test_a_folder_that_cannot_be_made_when_writing_is_one_line(tmp_path, monkeypatch):
    def refuse(self, *a, **kw):
        raise PermissionError(13, "Permission denied", str(self))
    monkeypatch.setattr(Path, "mkdir", refuse)
    with pytest.raises(RtError) as e:
        imagewrite.write_image(tmp_path / "new" / "x.png", np.zeros((2, 2, 3), np.float32), make_folders=True)
    assert str(e.value) == (f"cannot write '{tmp_path}/new/x.png': cannot make the folder '{tmp_path}/new': "
                            f"Permission denied")
    assert os.listdir(tmp_path) == []


@pytest.mark.skipif(os.geteuid() == 0, reason="root may write into any folder")
def test_an_unwritable_folder_for_real(project, run_rt):
    locked = project / "locked"
    locked.mkdir(mode=0o555)
    try:
        r = run_rt("a.lua", "-o", "locked/new/x.png", cwd=project)
    finally:
        locked.chmod(0o755)
    assert r.returncode == 2
    assert r.stderr == ("rt: cannot write 'locked/new/x.png': cannot make the folder 'locked/new': "
                        "the folder 'locked' is not writable\n")
