"""Hostile image files (issue 14, class 7): a small PNG that claims a huge size (a
decompression bomb) is refused before it is decoded, as one line naming it, wherever an
image is read: a texture, an environment background, `rt info` and `rt diff`."""
from __future__ import annotations

import struct
import subprocess
import sys
import zlib

import pytest

SCENE = """root = gr.node('root')
s = gr.sphere('s'); s:set_material(gr.material({1, 0, 0}, {0, 0, 0}, 10)); root:add_child(s)
TEXTURE
gr.render(root, 'o.png', 8, 8, {0, 0, 5}, {0, 0, -1}, {0, 1, 0}, 50, {0.3, 0.3, 0.3}, {}, OPTIONS)
"""


def bomb(path, side: int) -> None:
    """A PNG header claiming side x side RGB pixels, with a few rows of data: a few KB."""
    def chunk(kind: bytes, data: bytes) -> bytes:
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)
    rows = zlib.compress(b"\x00" * (side * 3 + 1) * 4, 9)
    path.write_bytes(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", side, side, 8, 2, 0, 0, 0)) +
                     chunk(b"IDAT", rows) + chunk(b"IEND", b""))


def rt(tmp_path, *args):
    return subprocess.run([sys.executable, "-m", "raytracer", *args], cwd=tmp_path, capture_output=True, text=True)


def one_line(p) -> str:
    assert p.returncode == 2, p.stderr
    assert "Traceback" not in p.stderr
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1, p.stderr
    return lines[0]


@pytest.mark.parametrize("side", [30000, 14000])   # far over the limit, and just over it (Pillow only warns there)
def test_a_bomb_texture_is_one_line(tmp_path, side):
    bomb(tmp_path / "bomb.png", side)
    (tmp_path / "s.lua").write_text(SCENE.replace("TEXTURE", "s:set_texture('bomb.png')").replace("OPTIONS", "{}"))
    line = one_line(rt(tmp_path, "s.lua", "-o", "o.png"))
    assert line == (f"s.lua:3: set_texture: cannot read image file 'bomb.png': the image claims {side * side} "
                    f"pixels, more than the 178956970 rt reads (a decompression bomb?)")


def test_a_bomb_environment_is_one_line(tmp_path):
    bomb(tmp_path / "sky.png", 30000)
    (tmp_path / "s.lua").write_text(SCENE.replace("TEXTURE", "").replace("OPTIONS", "{background = 'sky.png'}"))
    line = one_line(rt(tmp_path, "s.lua", "-o", "o.png"))
    assert "cannot read environment image 'sky.png'" in line and "decompression bomb" in line


@pytest.mark.parametrize("command", [["info", "bomb.png"], ["diff", "bomb.png", "bomb.png"]])
def test_info_and_diff_refuse_a_bomb(tmp_path, command):
    bomb(tmp_path / "bomb.png", 30000)
    line = one_line(rt(tmp_path, *command))
    assert line.startswith("bomb.png: ") and "the image claims 900000000 pixels" in line
