"""The fuzz targets' seed corpora (tests/fuzz/obj, tests/fuzz/images) replayed through the
same readers on every test run, so what the fuzzers found stays fixed without running them
(tests/fuzz/run.sh runs them, a minute each, in .ci/run). Among the seeds are the inputs
they found: an OBJ token of non-UTF-8 bytes (a UnicodeDecodeError traceback, now quoted as
\\xNN) and a PNG with a broken chunk (Pillow's SyntaxError, now a one-line error)."""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from raytracer import _core
from raytracer.errors import RtError
from raytracer.imageio.metadata import read_metadata
from raytracer.imageio.read import read_environment
from raytracer.textures.image import ImageError, read_image

FUZZ = Path(__file__).resolve().parent / "fuzz"
OBJS = sorted((FUZZ / "obj").iterdir())
IMAGES = sorted((FUZZ / "images").iterdir())


@pytest.mark.parametrize("path", OBJS, ids=[p.name for p in OBJS])
def test_obj_seed_parses_or_is_one_printable_line(path):
    try:
        mesh = _core.Mesh.parse(path.read_bytes(), path.name)
        assert mesh.triangle_count > 0
    except _core.ObjError as e:
        name, line, message = e.args
        assert name == path.name and line >= 1
        assert message.isascii() and message.isprintable(), message


@pytest.mark.parametrize("path", IMAGES, ids=[p.name for p in IMAGES])
def test_image_seed_reads_or_is_one_line(path):
    for read, error in ((read_image, ImageError), (lambda p: read_environment(str(p)), RtError),
                        (read_metadata, RtError)):
        try:
            read(path)
        except error as e:
            assert str(e).strip() and "\n" not in str(e).strip()


def test_found_obj_bytes_are_quoted_not_decoded():
    with pytest.raises(_core.ObjError) as e:
        _core.Mesh.parse((FUZZ / "obj" / "latin1_token.obj").read_bytes(), "latin1.obj")
    assert e.value.args == ("latin1.obj", 4, "expected a number for a vertex coordinate, got 'caf\\xe9'")
    long_token = b"v 0 0 0\nv " + b"\xff" * 100 + b" 0 0\n"
    with pytest.raises(_core.ObjError) as e:
        _core.Mesh.parse(long_token, "long.obj")
    assert e.value.args[2] == "expected a number for a vertex coordinate, got '" + "\\xff" * 16 + "...'"


def test_found_broken_png_is_one_line():
    with pytest.raises(ImageError, match=r"^broken image data \(SyntaxError: broken PNG file"):
        read_image(FUZZ / "images" / "broken_chunk.png")


def test_only_png_and_jpeg_are_decoded_by_pillow(tmp_path):
    from PIL import Image
    Image.new("RGB", (4, 4)).save(tmp_path / "really_a.gif", format="GIF")
    (tmp_path / "t.png").write_bytes((tmp_path / "really_a.gif").read_bytes())
    with pytest.raises(ImageError, match="cannot identify image file"):
        read_image(tmp_path / "t.png")


@pytest.mark.slow
@pytest.mark.parametrize("asset, use", [("latin1_token.obj", "m = gr.mesh('m', 'asset.obj')"),
                                        ("broken_chunk.png", "m = gr.sphere('m')\nm:set_texture(gr.texture('asset.png'))")])
def test_found_inputs_are_one_line_from_the_command(tmp_path, asset, use):
    suffix = Path(asset).suffix
    (tmp_path / f"asset{suffix}").write_bytes((FUZZ / ("obj" if suffix == ".obj" else "images") / asset).read_bytes())
    (tmp_path / "s.lua").write_text(f"root = gr.node('root')\n{use}\nroot:add_child(m)\n"
                                    "gr.render(root, 'o.png', 8, 8, {0, 0, 5}, {0, 0, -1}, {0, 1, 0}, 50, "
                                    "{0, 0, 0}, {})\n")
    p = subprocess.run([sys.executable, "-m", "raytracer", "s.lua"], cwd=tmp_path, capture_output=True, text=True)
    assert p.returncode == 2 and "Traceback" not in p.stderr, p.stderr
    assert len(p.stderr.strip().splitlines()) == 1, p.stderr
    assert not (tmp_path / "o.png").exists()
