"""Batch manifests that used to end in tracebacks or write one file twice (issue 14, class 9):
each is now one line naming the manifest's line, exit 2, before anything renders."""
from __future__ import annotations

import subprocess
import sys

import pytest

SCENE = """root = gr.node('root')
s = gr.sphere('s'); s:set_material(gr.material({1, 0, 0}, {0, 0, 0}, 10)); root:add_child(s)
gr.render(root, 'o.png', 8, 8, {0, 0, 5}, {0, 0, -1}, {0, 1, 0}, 50, {0.3, 0.3, 0.3}, {})
"""


def batch(tmp_path, manifest: str):
    (tmp_path / "sc.lua").write_text(SCENE)
    (tmp_path / "jobs.toml").write_text(manifest)
    return subprocess.run([sys.executable, "-m", "raytracer", "batch", "jobs.toml"], cwd=tmp_path,
                          capture_output=True, text=True)


@pytest.mark.parametrize("manifest,line", [
    ('[[job]]\nscene = "sc.lua"\noutput = "out/a.png"\n\n[[job]]\nscene = "sc.lua"\noutput = "out/../out/a.png"\n',
     "jobs.toml:7: job 2: output 'out/../out/a.png' is job 1's too; each job needs its own output"),
    ('job = [1, 2]\n', "jobs.toml:1: job 1: a table expected ([[job]] with scene = ...), got the number 1"),
    ('job = ["sc.lua"]\n', "jobs.toml:1: job 1: a table expected ([[job]] with scene = ...), got the string 'sc.lua'"),
    ('[[job]]\nscene = "sc.lua"\noutput = "o.png"\nfps = nan\n',
     "jobs.toml:4: job 1: fps: a number above 0 expected, got nan"),
])
def test_hostile_manifests_are_one_line(tmp_path, manifest, line):
    p = batch(tmp_path, manifest)
    assert p.returncode == 2 and "Traceback" not in p.stderr, p.stderr
    assert p.stderr.strip() == line
    assert not (tmp_path / "out").exists()


def test_an_output_under_a_file_is_refused_before_rendering(tmp_path):
    (tmp_path / "afile").write_text("not a folder")
    p = batch(tmp_path, '[[job]]\nscene = "sc.lua"\noutput = "afile/x.png"\n')
    assert p.returncode == 2 and "Traceback" not in p.stderr, p.stderr
    line = p.stderr.strip()
    assert line.startswith("jobs.toml:3: job 1: output: cannot write ") and line.endswith(
        "'afile' is a file, not a folder"), line
