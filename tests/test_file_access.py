"""What a scene may read and write (docs/cli.md, "What a scene may read and write";
raytracer/access.py): reads only in its own folder, the folders of the Lua files it loaded,
the current directory and the asset path, writes only in the current directory and its own
folder; --allow-read / --allow-write widen that, and what the user names (-o, a manifest's
output, render(output=)) is written anywhere. A name is judged by where it really points
(`..` and symbolic links resolved). Messages quote no more of a file than a short token.

Layout of each test: tmp/scn (the scene's folder), tmp/other (a folder outside it, with the
same files), tmp/run (the current directory of the command)."""
from __future__ import annotations

import os
import pickle
from dataclasses import dataclass

import numpy as np
import pytest
from PIL import Image

import raytracer
from raytracer.access import TOKEN_CHARS, Access
from raytracer.errors import RtError

TRI = "v -1 -1 0\nv 1 -1 0\nv 0 1 0\nf 1 2 3\n"
# One flat Bezier patch in the Newell teapot format (gr.patches).
PATCH = "1\n" + ",".join(map(str, range(1, 17))) + "\n16\n" + "\n".join(
    f"{x},{y},0" for y in range(4) for x in range(4)) + "\n"
READ_HINT = "; rt --allow-read DIR allows it"
WRITE_HINT = "; rt -o OUT or rt --allow-write DIR allows it"


def scene(mesh: str = "'tri.obj'", out: str = "'o.png'", before: str = "", options: str = "{}") -> str:
    """A scene of one triangle mesh (line 3 makes it); `before` goes in as line 2."""
    return (f"local root = gr.node('root')\n{before}\n"
            f"local m = gr.mesh('m', {mesh})\n"
            "m:set_material(gr.material({1, 1, 1}, {0, 0, 0}, 10))\nroot:add_child(m)\n"
            f"gr.render(root, {out}, 8, 8, {{0, 0, 5}}, {{0, 0, -1}}, {{0, 1, 0}}, 50, {{0.5, 0.5, 0.5}},"
            f" {{gr.light({{0, 0, 5}}, {{1, 1, 1}}, {{1, 0, 0}})}}, {options})\n")


@pytest.fixture
def tree(tmp_path):
    """tmp/scn, tmp/other and tmp/run, each with tri.obj, tex.png, patch.bpt, grid.npy and note.txt; scn/link.obj
    and scn/link.png are symbolic links into other/, run/outlink a link to other/."""
    for d in ("scn", "other", "run"):
        (tmp_path / d).mkdir()
        (tmp_path / d / "tri.obj").write_text(TRI)
        (tmp_path / d / "note.txt").write_text("hello\n")
        Image.fromarray(np.full((4, 4, 3), 200, np.uint8)).save(tmp_path / d / "tex.png")
        (tmp_path / d / "patch.bpt").write_text(PATCH)
        np.save(tmp_path / d / "grid.npy", np.zeros((2, 2, 2)))
    os.symlink(tmp_path / "other" / "tri.obj", tmp_path / "scn" / "link.obj")
    os.symlink(tmp_path / "other" / "tex.png", tmp_path / "scn" / "link.png")
    os.symlink(tmp_path / "other", tmp_path / "run" / "outlink")
    return tmp_path


def put(tree, text: str, name: str = "scn/s.lua"):
    p = tree / name
    p.parent.mkdir(parents=True, exist_ok=True)
    p.write_text(text)
    return p


@pytest.fixture
def rt(tree, monkeypatch, capsys):
    """rt(*ARGS, cwd=tmp/run, env={}) -> (returncode, stderr): rt in this process (as a
    subprocess does: tests/test_cli_errors.py runs those), here for speed."""
    from raytracer import cli

    def _rt(*args, cwd=None, env=None):
        capsys.readouterr()
        with monkeypatch.context() as m:
            m.chdir(cwd or tree / "run")
            for k, v in (env or {}).items():
                m.setenv(k, v)
            code = cli.main([str(a) for a in args])
        return Proc(code, capsys.readouterr().err)
    return _rt


@dataclass
class Proc:
    returncode: int
    stderr: str


def refused(proc, line: int, fn: str, name: str, hint: str = READ_HINT, what: str = "read") -> str:
    """The one-line refusal: `../scn/s.lua:LINE: FN: 'NAME' ... is outside ... (FOLDERS); HINT`."""
    assert proc.returncode == 2, proc.stderr
    err = proc.stderr
    assert err.count("\n") == 1 and "Traceback" not in err, err
    assert err.startswith(f"../scn/s.lua:{line}: {fn}: '{name}'"), err
    assert f" is outside the folders this scene may {what} (" in err and err.rstrip("\n").endswith(hint), err
    return err


# -- reads --------------------------------------------------------------------------------
# Each way a scene names a file outside its folders: absolute, `..`, a symbolic link out of it.
OUTSIDE = {"absolute": "{other}/FILE", "dotdot": "../other/FILE", "symlink": "link.EXT"}
# What names the file, as (fn in the message, the scene with NAME in it, file, the line).
READERS = {
    "gr.mesh": ("gr.mesh", lambda n: scene(mesh=f"'{n}'"), "tri.obj", 3),
    "gr.texture": ("gr.texture", lambda n: scene(before=f"local t = gr.texture('{n}')"), "tex.png", 2),
    "set_texture": ("set_texture", lambda n: scene().replace("root:add_child(m)", f"m:set_texture('{n}') root:add_child(m)"),
                    "tex.png", 5),
    "gr.normal_map": ("gr.normal_map", lambda n: scene(before=f"local t = gr.normal_map('{n}')"), "tex.png", 2),
    "background": ("gr.render: background", lambda n: scene(options=f"{{background = '{n}'}}"), "tex.png", 6),
    "io.open": ("io.open", lambda n: scene(before=f"local f = io.open('{n}')"), "note.txt", 2),
    "gr.patches": ("gr.patches", lambda n: scene(before=f"local p = gr.patches('p', '{n}')"), "patch.bpt", 2),
    "gr.volume": ("gr.volume", lambda n: scene(before=f"local v = gr.volume('v', '{n}', "
                                               "{transfer = {{0, 1, 1, 1, 1}}})"), "grid.npy", 2),
}


def outside_name(tree, how: str, file: str) -> str:
    ext = file.rsplit(".", 1)[1]
    if how == "symlink" and ext in ("txt", "bpt", "npy"):
        os.symlink(tree / "other" / file, tree / "scn" / f"link.{ext}")
    return OUTSIDE[how].replace("{other}", str(tree / "other")).replace("FILE", file).replace("EXT", ext)


@pytest.mark.parametrize("how", OUTSIDE)
@pytest.mark.parametrize("reader", READERS)
def test_reads_outside_the_scene_folders_are_refused(tree, rt, reader, how):
    fn, make, file, line = READERS[reader]
    name = outside_name(tree, how, file)
    put(tree, make(name))
    err = refused(rt("../scn/s.lua"), line, fn, name)
    assert f"({tree / 'scn'}, {tree / 'run'})" in err   # the folders it may read
    if how != "absolute":   # where the name really points
        assert f"'{name}' ({tree / 'other' / file})" in err
    assert not (tree / "run" / "o.png").exists()


@pytest.mark.parametrize("reader", READERS)
def test_the_same_reads_inside_are_allowed(tree, rt, reader):
    fn, make, file, line = READERS[reader]
    put(tree, make(file))          # scn/FILE, beside the scene
    proc = rt("../scn/s.lua", "-q")
    assert proc.returncode == 0, proc.stderr
    assert (tree / "run" / "o.png").is_file()


@pytest.mark.parametrize("widen", ["--allow-read", "--asset-path", "RT_ASSET_PATH", "cwd"])
@pytest.mark.parametrize("how", OUTSIDE)
def test_allow_read_asset_path_and_the_current_directory_widen_reads(tree, rt, widen, how):
    name = outside_name(tree, how, "tri.obj")
    put(tree, scene(mesh=f"'{name}'"))
    if widen == "cwd":   # run from tmp/, which holds other/
        proc = rt("scn/s.lua", "-q", "-o", "run/o.png", cwd=tree)
    elif widen == "RT_ASSET_PATH":
        proc = rt("../scn/s.lua", "-q", env={"RT_ASSET_PATH": str(tree / "other")})
    else:
        proc = rt("../scn/s.lua", "-q", widen, "../other")
    assert proc.returncode == 0, proc.stderr
    assert (tree / "run" / "o.png").is_file()


def test_a_refusal_happens_whether_or_not_the_file_is_there(tree, rt):
    put(tree, scene(mesh="'../other/nothing.obj'"))
    refused(rt("../scn/s.lua"), 3, "gr.mesh", "../other/nothing.obj")
    put(tree, scene(mesh="'nothing.obj'"))   # inside: the usual 'cannot find', every place looked
    proc = rt("../scn/s.lua")
    assert proc.returncode == 2 and "gr.mesh: cannot find OBJ file 'nothing.obj'" in proc.stderr


def test_files_loaded_with_require_name_files_from_their_own_folder(tree, rt):
    (tree / "scn" / "lib").mkdir()
    (tree / "scn" / "lib" / "part.obj").write_text(TRI)
    put(tree, "local M = {}\nfunction M.part() local m = gr.mesh('p', 'part.obj') return m end\n"
              "function M.out() local m = gr.mesh('q', '../../other/tri.obj') return m end\nreturn M\n", "scn/lib/shapes.lua")
    put(tree, scene().replace("gr.mesh('m', 'tri.obj')", "require('lib.shapes').part()"))
    proc = rt("../scn/s.lua", "-q")
    assert proc.returncode == 0, proc.stderr
    put(tree, scene().replace("gr.mesh('m', 'tri.obj')", "require('lib.shapes').out()"))
    err = rt("../scn/s.lua").stderr
    assert err.startswith("../scn/lib/shapes.lua:3: gr.mesh: '../../other/tri.obj' (") and READ_HINT in err, err


def test_classic_scenes_with_relative_names_are_unaffected(tree, rt):
    """A course scene run from its own folder: meshes by plain and subfolder names, the image
    beside it; and the same scene run from the folder above, as the course did."""
    (tree / "run" / "Assets").mkdir()
    (tree / "run" / "Assets" / "cow.obj").write_text(TRI)
    put(tree, scene(mesh="'Assets/cow.obj'", out="'classic.png'").replace(
        "root:add_child(m)", "root:add_child(m) root:add_child(gr.mesh('t', 'tri.obj'))"), "run/classic.lua")
    proc = rt("classic.lua", "-q")
    assert proc.returncode == 0, proc.stderr
    assert (tree / "run" / "classic.png").is_file()
    proc = rt("run/classic.lua", "-q", cwd=tree)   # from above: names relative to the scene's folder
    assert proc.returncode == 0, proc.stderr
    assert (tree / "classic.png").is_file()


# -- writes -------------------------------------------------------------------------------
@pytest.mark.parametrize("out,shown", [("{other}/x.png", None), ("../x.png", "{tmp}/x.png"),
                                       ("outlink/x.png", "{other}/x.png")])
def test_writes_outside_are_refused(tree, rt, out, shown):
    name = out.replace("{other}", str(tree / "other"))
    put(tree, scene(out=f"'{name}'"))
    err = refused(rt("../scn/s.lua"), 6, "gr.render", name, WRITE_HINT, "write")
    assert f"({tree / 'run'}, {tree / 'scn'})" in err
    if shown:
        assert f"'{name}' ({shown.replace('{tmp}', str(tree)).replace('{other}', str(tree / 'other'))})" in err
    assert not (tree / "other" / "x.png").exists() and not (tree / "x.png").exists()


def test_writes_to_the_scene_folder_and_the_current_directory_are_allowed(tree, rt):
    put(tree, scene(out=f"'{tree / 'scn' / 'beside.png'}'"))
    assert rt("../scn/s.lua", "-q").returncode == 0
    assert (tree / "scn" / "beside.png").is_file()
    put(tree, scene(out="'here.png'"))
    assert rt("../scn/s.lua", "-q").returncode == 0
    assert (tree / "run" / "here.png").is_file()


def test_o_writes_anywhere_and_allow_write_widens(tree, rt):
    put(tree, scene(out=f"'{tree / 'other' / 'x.png'}'"))
    proc = rt("../scn/s.lua", "-q", "-o", tree / "other" / "mine" / "y.png")
    assert proc.returncode == 0, proc.stderr
    assert (tree / "other" / "mine" / "y.png").is_file()
    proc = rt("../scn/s.lua", "-q", "--allow-write", "../other")
    assert proc.returncode == 0, proc.stderr
    assert (tree / "other" / "x.png").is_file()


def test_animation_frames_are_checked_as_the_script_names_them(tree, rt):
    put(tree, scene(out=f"'{tree / 'other' / 'f.png'}'"))
    refused(rt("../scn/s.lua", "--frames", "1-2"), 6, "gr.render",
            str(tree / "other" / "f_0001.png"), WRITE_HINT, "write")
    proc = rt("../scn/s.lua", "--frames", "1-2", "-q", "-o", tree / "other" / "g_%04d.png")
    assert proc.returncode == 0 and (tree / "other" / "g_0002.png").is_file()


def test_a_flag_folder_must_exist(tree, rt):
    put(tree, scene())
    for flag in ("--allow-read", "--allow-write"):
        proc = rt("../scn/s.lua", flag, "nothere")
        assert proc.returncode == 2 and proc.stderr == f"rt: {flag}: a folder expected, got 'nothere' (no such folder)\n"


# -- messages quote a short token at most ----------------------------------------------------
def test_parse_errors_quote_a_short_token(tree, rt):
    (tree / "scn" / "bad.obj").write_text("v 0 0 0\nv hunter2-secret-and-the-rest-of-the-line 0 0\n")
    put(tree, scene(mesh="'bad.obj'"))
    err = rt("../scn/s.lua").stderr
    assert err.startswith("../scn/bad.obj:2: expected a number for a vertex coordinate, got 'hunter2-secret-a...'")
    assert "rest" not in err and TOKEN_CHARS == 16
    # The same file outside the folders is never parsed: nothing of it is quoted.
    (tree / "other" / "bad.obj").write_text("v hunter2-secret 0 0\n")
    put(tree, scene(mesh=f"'{tree / 'other' / 'bad.obj'}'"))
    err = rt("../scn/s.lua").stderr
    assert "hunter2" not in err and "is outside the folders this scene may read" in err
    # Lua's syntax errors quote the token they met: a long string is cut short too.
    put(tree, "x = 'a' 'hunter2-secret-and-much-more'\n")
    err = rt("../scn/s.lua").stderr
    assert err == "../scn/s.lua:1: unexpected symbol near ''hunter2-secret-...'\n"


# -- the Python API ---------------------------------------------------------------------------
def test_the_api_has_the_same_policy_with_allow_read(tree, monkeypatch):
    monkeypatch.chdir(tree / "run")
    outside = tree / "other" / "tri.obj"
    path = put(tree, scene(mesh=f"'{outside}'"))
    with pytest.raises(RtError) as e:
        raytracer.load(path)
    assert e.value.line == 3 and e.value.message.startswith(f"gr.mesh: '{outside}' is outside the folders")
    assert e.value.message.endswith("; allow_read=[DIR] allows it")
    assert raytracer.load(path, allow_read=[tree / "other"])[0].width == 8
    assert raytracer.load(path, asset_path=[str(tree / "other")])[0].width == 8
    # output= is the caller's: written wherever it points, also where the scene may not write.
    img = raytracer.render(path, allow_read=[str(tree / "other")], output=tree / "other" / "api" / "o.png")
    assert img.shape == (8, 8, 3) and (tree / "other" / "api" / "o.png").is_file()
    with pytest.raises(RtError, match=r"^allow_read: a folder expected, got '.*nothere' \(no such folder\)$"):
        raytracer.load(path, allow_read=[tree / "nothere"])
    with pytest.raises(RtError, match="a list of folders expected"):
        raytracer.load(path, allow_read=str(tree / "other"))


def test_the_policy_crosses_to_dask_workers_as_the_clients(tree, monkeypatch):
    """A tile or a batch unit carries the client's policy (with its current directory), and the
    worker's load obeys it: render_tile is what a worker runs."""
    from raytracer.distributed.tiles import TileSpec, render_tile
    from raytracer.driver import RenderSettings
    monkeypatch.chdir(tree / "run")
    path = put(tree, scene(mesh=f"'{tree / 'other' / 'tri.obj'}'"))
    allowed, default = Access.make([tree / "other"]), Access.make()
    assert pickle.loads(pickle.dumps(allowed)) == allowed and allowed.cwd == str(tree / "run")
    base = dict(scene=str(path), scene_hash=raytracer.load(path, access=allowed).scene_hash, bounds=False,
                asset_path=(), frame=1, frames=1, fps=24.0, index=0, settings=RenderSettings(threads=1), rows=(0, 8))
    monkeypatch.chdir(tree)   # a worker elsewhere: the client's folders still decide
    rows, image, *_ = render_tile(TileSpec(**base, access=allowed))
    assert rows == (0, 8) and image.shape == (8, 8, 3)
    with pytest.raises(RtError, match="is outside the folders this scene may read"):
        render_tile(TileSpec(**base, access=default))


# -- rt batch -------------------------------------------------------------------------------
def test_batch_the_manifest_folder_counts_and_its_outputs_go_anywhere(tree, rt):
    jobs = tree / "jobs"
    jobs.mkdir()
    (jobs / "m.obj").write_text(TRI)
    put(tree, scene(mesh=f"'{jobs / 'm.obj'}'", out="'mine.png'"))   # reads in the manifest's folder
    (jobs / "a.toml").write_text(f"[[job]]\nscene = '../scn/s.lua'\n\n[[job]]\nname = 'b'\nscene = '../scn/s.lua'\n"
                                 f"output = '{tree / 'other' / 'b.png'}'\n")
    proc = rt("batch", jobs / "a.toml", "-q")
    assert proc.returncode == 0, proc.stderr
    assert (jobs / "mine.png").is_file() and (tree / "other" / "b.png").is_file()
    put(tree, scene(mesh=f"'{jobs / 'm.obj'}'", out=f"'{tree / 'other' / 'own.png'}'"))
    (jobs / "c.toml").write_text("[[job]]\nscene = '../scn/s.lua'\n")
    proc = rt("batch", jobs / "c.toml", "-q")
    assert proc.returncode == 2 and proc.stderr.count("\n") == 1, proc.stderr
    assert proc.stderr.startswith(f"{tree / 'scn' / 's.lua'}:6: gr.render: '{tree / 'other' / 'own.png'}' is outside")
    assert proc.stderr.endswith("; the job's output or rt batch --allow-write DIR allows it\n")
    proc = rt("batch", jobs / "c.toml", "-q", "--allow-write", tree / "other")
    assert proc.returncode == 0, proc.stderr
    assert (tree / "other" / "own.png").is_file()


def test_as_a_command_a_refusal_is_one_line_and_exit_2(tree, run_rt):
    put(tree, scene(mesh=f"'{tree / 'other' / 'tri.obj'}'"))
    refused(run_rt("../scn/s.lua", cwd=tree / "run"), 3, "gr.mesh", str(tree / "other" / "tri.obj"))
    proc = run_rt("../scn/s.lua", "-q", "--allow-read", tree / "other", cwd=tree / "run")
    assert proc.returncode == 0 and (tree / "run" / "o.png").is_file(), proc.stderr
