"""Shared fixtures for the unit and CLI tests.

Helpers are fixtures (not importable functions) so the tests work under any pytest import
mode. Expected values in the tests are always computed independently of rt (by hand or
with numpy); these helpers only write files and run things.
"""
from __future__ import annotations

import importlib.metadata
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

# rt's --update-refs (raytracer/regress/pytest_plugin.py), loaded the way users load it. An
# install made while rt still declared a pytest11 entry point loads it by that until
# `pip install -e .` runs again, and pytest refuses a plugin loaded twice.
_BY_ENTRY_POINT = any(ep.value == "raytracer.regress.pytest_plugin"
                      for ep in importlib.metadata.entry_points(group="pytest11"))
pytest_plugins = [] if _BY_ENTRY_POINT else ["raytracer.regress.pytest_plugin"]

SHARED = Path(__file__).resolve().parents[2] / "shared"
MESHES = SHARED / "meshes"

# A render call that renders nothing in particular: appended to scripts whose point is
# the calls before it.
RENDER_NOTHING = ('gr.render(gr.node("nothing"), "unused.png", 4, 4, {0, 0, 0}, {0, 0, -1}, '
                  '{0, 1, 0}, 50, {0, 0, 0}, {})')


@pytest.fixture
def shared_meshes() -> Path:
    """/work/shared/meshes (../shared/meshes beside the clone), or skip."""
    if not (MESHES / "cow.obj").is_file():
        pytest.skip(f"shared meshes not found at {MESHES} (CI has ../shared beside the clone)")
    return MESHES


@pytest.fixture
def write(tmp_path):
    """write(name, text, dedent=True) -> Path: a file in tmp_path (folders created)."""
    def _write(name: str, text: str, dedent: bool = True, newline: str | None = None) -> Path:
        p = tmp_path / name
        p.parent.mkdir(parents=True, exist_ok=True)
        body = textwrap.dedent(text) if dedent else text
        with open(p, "w", encoding="utf-8", newline=newline or "\n") as f:
            f.write(body)
        return p
    return _write


@pytest.fixture
def load():
    """load(path) -> list of RenderJob, via the public raytracer.api.load."""
    from raytracer.api import load as _load
    return _load


@pytest.fixture
def core():
    from raytracer import _core
    return _core


@pytest.fixture
def make_scene(core):
    """make_scene(shapes=[(kind, M)], meshes=[(mesh, [M, ...])]) -> committed _core.Scene.

    kind: a _core.ShapeKind (sphere, box). M: 4x4 or 3x4 world_from_object. Material index = position in
    the list (shapes first, then mesh instances), so tests can tell what was hit."""
    def _make(shapes=(), meshes=()):
        s = core.Scene()
        mat = 0
        if shapes:
            kinds = np.array([k for k, _ in shapes], dtype=np.int32)
            mats = np.array([np.asarray(m, dtype=np.float64)[:3] for _, m in shapes])
            s.add_shapes(kinds, mats, np.arange(len(shapes), dtype=np.int32))
            mat = len(shapes)
        for mesh, ms in meshes:
            arr = np.array([np.asarray(m, dtype=np.float64)[:3] for m in ms])
            s.add_mesh_instances(mesh, arr, np.arange(mat, mat + len(ms), dtype=np.int32))
            mat += len(ms)
        s.set_materials([core.Material()] * max(mat, 1))   # grey: the core's default material
        s.set_lights([])
        s.commit()
        return s
    return _make


@pytest.fixture
def run_rt():
    """run_rt(*args, cwd=...) -> CompletedProcess of `python -m raytracer ARGS`."""
    def _run(*args, cwd, timeout=60):
        return subprocess.run([sys.executable, "-m", "raytracer", *map(str, args)], cwd=cwd,
                              capture_output=True, text=True, timeout=timeout)
    return _run


@pytest.fixture
def render_nothing() -> str:
    return RENDER_NOTHING
