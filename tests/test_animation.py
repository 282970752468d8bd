"""Animation: the script reads frame, frames and time; `rt --frames A-B -o out_%04d.png`
renders each frame to its own file; meshes are parsed once for all frames."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from PIL import Image

import raytracer
from raytracer.imageio.metadata import read_metadata

ROOT = Path(__file__).resolve().parent.parent
SPIN = ROOT / "scenes" / "animation" / "spin.lua"
# spin.lua reads ../meshes/torus.obj, outside its own folder: run from elsewhere than the
# repository, it needs that folder allowed (docs/cli.md, "What a scene may read and write").
READ_SCENES = ("--allow-read", str(ROOT / "scenes"))

# The globals end up in the image: width = 10 + frame, height = 4 + frames, and the
# sphere's x = time (seconds) so time can be read back from the scene.
GLOBALS_SCENE = """\
local s = gr.sphere('s')
s:translate(time, 0, 0)
gr.render(s, 'g.png', 10 + frame, 4 + frames, {0, 0, 5}, {0, 0, -1}, {0, 1, 0}, 50,
          {0.2, 0.2, 0.2}, {})
"""


def _sphere_x(job) -> float:
    return float(job.flat.shape_matrices[0][0, 3])


def test_globals_without_frames_are_frame_1_of_1_at_time_0(write):
    job = raytracer.load(write("g.lua", GLOBALS_SCENE))[0]
    assert (job.width, job.height, _sphere_x(job)) == (11, 5, 0.0)


@pytest.mark.parametrize("frame,frames,fps", [(1, 10, 24), (7, 10, 24), (13, 120, 30), (120, 120, 12.5)])
def test_frame_time_and_frames_reach_the_script(write, frame, frames, fps):
    job = raytracer.load(write("g.lua", GLOBALS_SCENE), frame=frame, frames=frames, fps=fps)[0]
    assert job.width == 10 + frame and job.height == 4 + frames
    assert _sphere_x(job) == pytest.approx((frame - 1) / fps, abs=1e-12)


@pytest.mark.slow
def test_frames_option_writes_numbered_files_with_their_frame(tmp_path, run_rt):
    proc = run_rt(SPIN, "--frames", "3-5", "--size", "40x30", "-o", "out_%04d.png", "-q", *READ_SCENES, cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out_0003.png", "out_0004.png", "out_0005.png"]
    meta = read_metadata(tmp_path / "out_0004.png")
    assert (meta["rt.frame"], meta["rt.frames"], meta["rt.time"]) == ("4", "3", str(3 / 24))
    # Each file is that frame, as the API renders it alone (frames=3 as in the range).
    for f in (3, 5):
        png = np.asarray(Image.open(tmp_path / f"out_{f:04d}.png").convert("RGB"), dtype=np.int32)
        img = raytracer.render(SPIN, size=(40, 30), frame=f, frames=3)
        assert np.array_equal(png, np.floor(np.clip(img, 0, 1) * 255 + 0.5).astype(np.int32))
    a, b = (np.asarray(Image.open(tmp_path / n)) for n in ("out_0003.png", "out_0004.png"))
    assert np.abs(a.astype(int) - b).mean() > 1, "the frames differ: the torus turns, the ball moves"


def test_frames_without_output_number_the_scripts_name(tmp_path, run_rt):
    proc = run_rt(SPIN, "--frames", "1-2", "--size", "16x12", "-q", *READ_SCENES, cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["spin_0001.png", "spin_0002.png"]


@pytest.mark.parametrize("args,message", [
    (["--frames", "5-2"], "--frames: the last frame must not come before the first, got '5-2'"),
    (["--frames", "1..4"], "--frames: expected FIRST-LAST or N (like 1-120), got '1..4'"),
    (["--frames", "1-4", "-o", "out.png"], "-o: with --frames the name needs the frame number as %d or %04d"),
    (["--fps", "0", "--frames", "1-2"], "--fps: a number above 0 expected, got 0"),
])
def test_bad_frame_arguments_are_one_line_errors(tmp_path, run_rt, args, message):
    proc = run_rt(SPIN, *args, *READ_SCENES, cwd=tmp_path)
    assert proc.returncode == 2
    assert proc.stderr.count("\n") == 1 and message in proc.stderr and "Traceback" not in proc.stderr
    assert list(tmp_path.iterdir()) == []


def test_meshes_are_parsed_once_for_all_frames(tmp_path, monkeypatch):
    """The torus OBJ is read by the core's parser once for five frames."""
    from raytracer import _core, cli
    from raytracer.scene import assets

    calls = []

    class CountingCore:
        ObjError = _core.ObjError

        class Mesh:
            @staticmethod
            def load(path):
                calls.append(Path(path).name)
                return _core.Mesh.load(path)

    assets.clear_mesh_cache()
    monkeypatch.setattr(assets, "_core", CountingCore)
    monkeypatch.chdir(tmp_path)
    assert cli.main([str(SPIN), "--frames", "1-5", "--size", "16x12", "-o", "f_%02d.png", "-q", *READ_SCENES]) == 0
    assert calls == ["torus.obj"]
    assert len(list(tmp_path.glob("f_0?.png"))) == 5
    assets.clear_mesh_cache()


def test_a_frame_matches_its_reference():
    """Frame 7 of 48 of spin.lua (torus turned 45 degrees, ball at the top of its bounce)
    against tests/refs/spin-7of48.png; the next frame is already over the threshold, so the
    reference pins the frame globals down, not just the scene."""
    from raytracer.regress import assert_image_matches, compare
    ref = Path(__file__).resolve().parent / "refs" / "spin-7of48.png"
    assert_image_matches(raytracer.render(SPIN, frame=7, frames=48, size=(160, 120)), ref, flip=0.02)
    assert compare(ref, raytracer.render(SPIN, frame=8, frames=48, size=(160, 120))).flip > 0.02
