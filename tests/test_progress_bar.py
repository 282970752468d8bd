"""The render progress bar goes to stderr only when stderr is a terminal (and not with -q):
a log file or a pipe gets the closing line on stdout and no bars."""
from __future__ import annotations

import argparse
import io
import sys

import pytest

from raytracer import cli

SCENE = """\
local root = gr.node('root')
root:add_child(gr.sphere('s'))
gr.render(root, 'out.png', 8, 6, {0, 0, 5}, {0, 0, -1}, {0, 1, 0}, 50, {0.1, 0.1, 0.1}, {})
"""


class FakeStderr(io.StringIO):
    def __init__(self, tty: bool):
        super().__init__()
        self.tty = tty

    def isatty(self) -> bool:
        return self.tty


@pytest.mark.parametrize("tty, quiet, shown", [(True, False, True), (False, False, False), (True, True, False)])
def test_the_bar_only_on_a_terminal(monkeypatch, tty, quiet, shown):
    monkeypatch.setattr(sys, "stderr", FakeStderr(tty))
    assert cli._show_progress(argparse.Namespace(quiet=quiet)) is shown


def test_rt_into_a_log_makes_no_bar(tmp_path, monkeypatch):
    (tmp_path / "s.lua").write_text(SCENE)
    monkeypatch.chdir(tmp_path)
    asked = []
    real = cli._Progress

    def recording(rows, label, enabled):
        asked.append(enabled)
        return real(rows, label, enabled)

    monkeypatch.setattr(cli, "_Progress", recording)
    monkeypatch.setattr(sys, "stderr", FakeStderr(False))
    assert cli.main(["s.lua"]) == 0
    monkeypatch.setattr(sys, "stderr", FakeStderr(True))
    assert cli.main(["s.lua"]) == 0
    assert asked == [False, True] and (tmp_path / "out.png").is_file()
