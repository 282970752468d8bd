"""Memory (issue 14, class 6): a render, a texture, an environment, an animation or a batch
too big for the memory left is refused before it allocates, in one line naming the size and
the limit, exit 2; an allocation that fails anyway (MemoryError, the core's std::bad_alloc)
is the same kind of line. Each case runs `rt` in a subprocess under an address-space limit
(RLIMIT_AS, as `ulimit -v` sets it), so nothing here takes the memory it is refused."""
from __future__ import annotations

import resource
import subprocess
import sys

import numpy as np
import pytest

from raytracer import memory

pytestmark = pytest.mark.slow

LIMIT = 3 << 30   # the address space rt gets here: enough to start and render small images
SCENE = """\
root = gr.node('root')
s = gr.sphere('s')
s:set_material(gr.material({0.7, 0.2, 0.2}, {0.5, 0.5, 0.5}, 25))
TEXTURE
root:add_child(s)
gr.render(root, 'o.png', 16, 12, {0, 0, 5}, {0, 0, -1}, {0, 1, 0}, 50, {0.1, 0.1, 0.1},
          {gr.light({3, 6, 4}, {0.9, 0.9, 0.9}, {1, 0, 0})}, OPTIONS)
"""


def _limit():
    resource.setrlimit(resource.RLIMIT_AS, (LIMIT, LIMIT))


def rt(tmp_path, *args, env=None):
    return subprocess.run([sys.executable, "-m", "raytracer", *args], cwd=tmp_path, capture_output=True, text=True,
                          preexec_fn=_limit, env=env, timeout=600)


def one_line(p) -> str:
    assert "Traceback" not in p.stderr, p.stderr
    assert p.returncode == 2, (p.returncode, p.stderr)
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1, p.stderr
    return lines[0]


def scene(tmp_path, texture: str = "", options: str = "{}") -> None:
    (tmp_path / "s.lua").write_text(SCENE.replace("TEXTURE", texture).replace("OPTIONS", options))


def big_png(path, side: int) -> None:
    """A side x side black PNG: a few hundred KB on disk, side^2 pixels to decode."""
    from PIL import Image
    Image.fromarray(np.zeros((side, side, 3), np.uint8)).save(path, compress_level=1)


def test_a_6000x6000_image_is_refused_before_rendering(tmp_path):
    scene(tmp_path)
    line = one_line(rt(tmp_path, "s.lua", "--size", "6000x6000", "-o", "o.png"))
    assert line.startswith("s.lua:6: gr.render: an image of 6000x6000 pixels at 1 spp needs about "), line
    assert "of memory available (ulimit -v)" in line
    assert not (tmp_path / "o.png").exists()


def test_the_image_size_from_the_script_is_checked_too(tmp_path):
    (tmp_path / "s.lua").write_text("gr.render(gr.node('r'), 'o.png', 6000, 6000, {0, 0, 5}, {0, 0, -1}, "
                                    "{0, 1, 0}, 50, {0, 0, 0}, {})\n")
    line = one_line(rt(tmp_path, "s.lua"))
    assert line.startswith("s.lua:1: gr.render: an image of 6000x6000 pixels"), line


def test_a_12000x12000_texture_is_refused_before_decoding(tmp_path):
    big_png(tmp_path / "big.png", 12000)
    scene(tmp_path, "s:set_texture(gr.texture('big.png'))")
    line = one_line(rt(tmp_path, "s.lua", "-o", "o.png"))
    assert line.startswith("s.lua:4: gr.texture: cannot read image file 'big.png': a texture image of "
                           "12000x12000 pixels needs about "), line
    assert line.endswith("of memory available (ulimit -v)")


def test_a_large_environment_image_is_refused_before_decoding(tmp_path):
    big_png(tmp_path / "sky.png", 12000)
    scene(tmp_path, options="{background = 'sky.png', integrator = 'path'}")
    line = one_line(rt(tmp_path, "s.lua", "-o", "o.png"))
    assert "cannot read environment image 'sky.png': an environment image of 12000x12000 pixels needs about" in line


def test_rt_memory_limit_is_a_limit_of_its_own(tmp_path):
    scene(tmp_path)
    env = {**__import__("os").environ, "RT_MEMORY_LIMIT": "1M"}
    line = one_line(rt(tmp_path, "s.lua", "--size", "200x200", "-o", "o.png", env=env))
    assert line.endswith("more than the 1 MiB of memory available (RT_MEMORY_LIMIT)"), line
    env["RT_MEMORY_LIMIT"] = "lots"
    line = one_line(rt(tmp_path, "s.lua", "-o", "o.png", env=env))
    assert line == "rt: RT_MEMORY_LIMIT: a size in bytes expected (like 4G, 512M or 2000000000), got 'lots'"


def test_a_billion_frames_take_no_memory_up_front(tmp_path):
    # The frames are a range, not a list: frame 1 renders at once; the script stops at frame 2.
    (tmp_path / "s.lua").write_text(
        "if frame == 2 then error('stop at frame ' .. frame .. ' of ' .. frames) end\n"
        "gr.render(gr.node('r'), 'o.png', 4, 4, {0, 0, 5}, {0, 0, -1}, {0, 1, 0}, 50, {0, 0, 0}, {})\n")
    p = rt(tmp_path, "s.lua", "--frames", "1-1000000000", "-o", "f_%04d.png", "-q")
    assert one_line(p) == "s.lua:1: stop at frame 2 of 1000000000"
    assert (tmp_path / "f_0001.png").exists()


def test_a_batch_of_1e8_frames_is_refused_before_it_is_planned(tmp_path):
    scene(tmp_path)
    (tmp_path / "jobs.toml").write_text('[[job]]\nscene = "s.lua"\noutput = "out/f_%04d.png"\n'
                                        'frames = "1-100000000"\n')
    line = one_line(rt(tmp_path, "batch", "jobs.toml"))
    assert line.startswith("jobs.toml: a batch of 100000000 frames needs about "), line
    assert line.endswith("of memory available (ulimit -v)")
    assert not (tmp_path / "out").exists()


def test_the_largest_spp_allocates_nothing_per_sample_up_front(tmp_path):
    # --spp at its maximum (2^20) on a small image: the passes are planned, not the samples.
    # Under the limit it renders (4x4 pixels take 2^24 samples, a few seconds).
    scene(tmp_path)
    p = rt(tmp_path, "s.lua", "--size", "2x2", "--spp", "1048576", "-o", "o.png", "-q")
    assert p.returncode == 0, p.stderr
    assert (tmp_path / "o.png").exists()


def test_an_allocation_that_fails_anyway_is_one_line(tmp_path):
    # An allocation past what the estimate foresaw: the render's film made a million times
    # wider than the estimate was told, so the core's own std::bad_alloc is what happens.
    code = ("import sys, raytracer.driver as d\n"
            "real = d.Film\n"
            "d.Film = lambda width, *a, **k: real(width * 1000000, *a, **k)\n"
            "from raytracer.cli import main\n"
            "sys.exit(main(sys.argv[1:]))\n")
    scene(tmp_path)
    p = subprocess.run([sys.executable, "-c", code, "s.lua", "-o", "o.png"], cwd=tmp_path, capture_output=True,
                       text=True, preexec_fn=_limit)
    line = one_line(p)
    assert line.startswith("rt: out of memory: an allocation failed with "), line
    assert "of memory available (ulimit -v)" in line
    assert not (tmp_path / "o.png").exists()


def test_parse_size():
    assert memory.parse_size("4G") == 4 << 30
    assert memory.parse_size("512m") == 512 << 20
    assert memory.parse_size("1.5 GiB") == 3 << 29
    assert memory.parse_size("2000000000") == 2_000_000_000


def test_available_takes_the_least_limit(monkeypatch):
    monkeypatch.setenv("RT_MEMORY_LIMIT", "3M")
    assert memory.available() == (3 << 20, "RT_MEMORY_LIMIT")
    monkeypatch.delenv("RT_MEMORY_LIMIT")
    have, source = memory.available()
    assert have > 0 and source in ("ulimit -v", "cgroup memory.max", "MemAvailable in /proc/meminfo")


def test_a_single_use_scene_lets_its_shapes_go_once_the_core_has_them(write, load):
    """The rt command renders each job once (FlatScene.single_use): the Python copy of the
    shapes' matrices is dropped before the BVH is built (the peak of a big scene's memory),
    and building a second core scene from it says why it cannot."""
    from raytracer.driver import build_core_scene

    path = write("boxes.lua", "local root = gr.node('root')\nfor i = 1, 50 do root:add_child(gr.nh_box('b' .. i, "
                 "{i, 0, 0}, 0.5)) end\ngr.render(root, 'x.png', 8, 8, {0, 0, 10}, {0, 0, -1}, {0, 1, 0}, 50, "
                 "{0, 0, 0}, {})\n")
    job = load(path)[0]
    job.flat.single_use = True
    scene = build_core_scene(job)
    scene.commit()
    assert job.flat.shape_matrices is None and job.flat.instance_count == 50
    t, _, _ = scene.intersect(np.array([[3.0, 0, 5]]), np.array([[0.0, 0, -1]]))
    assert abs(t[0] - 4.5) < 1e-6
    with pytest.raises(RuntimeError, match="handed to a core scene already"):
        build_core_scene(job)
