"""`rt --help` names the subcommands (one line each) as well as the render flags."""
from __future__ import annotations

import re

import pytest


def test_help_lists_the_subcommands_and_the_flags(run_rt, tmp_path):
    r = run_rt("--help", cwd=tmp_path)
    assert r.returncode == 0 and r.stderr == ""
    text = r.stdout
    for word, args in (("batch", "JOBS.toml"), ("diff", "REF OUT"), ("info", "IMAGE..."), ("explain", "SCENE X Y")):
        lines = [x for x in text.splitlines() if x.startswith(f"  rt {word} ")]
        assert len(lines) == 1, text
        assert re.fullmatch(rf"  rt {word} {re.escape(args)} +\S.{{10,}}", lines[0]), lines[0]
    for flag in ("-o OUT, --output OUT", "--spp N", "--frames A-B", "--integrator NAME", "-q, --quiet"):
        assert flag in text
    assert text.index("subcommands") < text.index("positional arguments")   # near the top, found first


@pytest.mark.parametrize("word", ["batch", "diff", "info", "explain"])
def test_each_subcommand_has_its_own_help(run_rt, tmp_path, word):
    r = run_rt(word, "--help", cwd=tmp_path)
    assert r.returncode == 0 and r.stdout.startswith(f"usage: rt {word} ")
