#!/usr/bin/env python3
"""Renders the examples of docs/gr-api.md and docs/media.md marked `<!-- example: NAME -->` into
docs/images/NAME.png (each example names its own image in its gr.render call; -o puts it
here). Mesh files are looked up in scenes/ (the bundled meshes/).

    python3 docs/images/render_examples.py [NAME ...]
"""
from __future__ import annotations

import re
import subprocess
import sys
import tempfile
from pathlib import Path

DOCS = Path(__file__).resolve().parent.parent
REPO = DOCS.parent
EXAMPLE = re.compile(r"<!-- example: (\w+) -->\s*```lua\n(.*?)```", re.S)


PAGES = ("gr-api.md", "media.md")   # the docs pages whose examples have images


def examples() -> dict[str, str]:
    return {name: code for page in PAGES for name, code in EXAMPLE.findall((DOCS / page).read_text())}


def render(name: str, code: str, out: Path, size: str | None = None) -> subprocess.CompletedProcess:
    with tempfile.TemporaryDirectory() as tmp:
        script = Path(tmp) / f"{name}.lua"
        script.write_text(code)
        cmd = [sys.executable, "-m", "raytracer", str(script), "-q", "-o", str(out),
               "--asset-path", str(REPO / "scenes")]
        if size:
            cmd += ["--size", size]
        return subprocess.run(cmd, capture_output=True, text=True, cwd=tmp)


if __name__ == "__main__":
    wanted = set(sys.argv[1:])
    for name, code in examples().items():
        if wanted and name not in wanted:
            continue
        image = re.search(r"gr\.render\([^,]+,\s*'([^']+)'", code).group(1)
        proc = render(name, code, DOCS / "images" / image)
        print(f"{name}: {'docs/images/' + image if proc.returncode == 0 else proc.stderr.strip()}")
