"""Every code block in docs/*.md and README.md runs as shown.

Each fenced block (and each 4-space indented block of README.md) is one test, named
FILE:LINE. The fence language says how it runs:

- ``lua``: a whole scene (it calls gr.render and takes none of STAGE's names as given) is
  saved in a copy of scenes/ and each of its gr.render calls is rendered at 16x12, 1 spp.
  Anything else is a fragment: it runs in the sandbox after STAGE (the few names the docs'
  fragments take as given) with a trivial gr.render appended.
- ``python``: runs with this Python in a temp copy of scenes/ and tests/refs/, after the
  earlier python blocks of the same file, in one namespace (blocks build on each other).
- ``console`` (``$ `` prompts, the other lines the output shown), ``sh``, ``bash`` and
  README's indented blocks (one command a line): each command runs in bash in a temp copy,
  with ``rt`` and ``python3`` this install's. Renders are shrunk (``--size`` to 32 pixels
  wide, ``--spp`` to at most 4). A command must exit 0, or what a following ``$ echo $?``
  shows, or what its comment says (``# ... exit 1 over 0.02``: 0 or 1). Output lines shown
  that hold no measurement (no decimals, no WxH sizes, no ``...``) must appear in what the
  commands print. NOT_RUN_COMMANDS are left out, with the reason.
- ``toml``: a batch manifest, loaded beside scenes/batch/jobs.toml. ``obj``: a mesh file,
  rendered as a gr.mesh.
- ``text``: not code (diagrams, listings of messages or of output); not run.

A block whose first line names a file (``-- tiny.lua: ...``, ``# tet.obj: ...``) is also
that file: it is written into every copy, beside the scene and in the current folder, for
the blocks that use it (docs/cli.md runs ``rt tiny.lua``). README's placeholders
``scene.lua`` (tiny.lua), ``ref.png`` and ``out.png`` (renders of it) are in its copies too.

A block that cannot run here is marked on a line before it, ``<!-- not run: REASON -->``,
and is reported as skipped with that reason.
"""
from __future__ import annotations

import os
import re
import shlex
import shutil
import subprocess
import sys
import warnings
from dataclasses import dataclass
from pathlib import Path

import pytest

from raytracer.errors import SceneWarning

ROOT = Path(__file__).resolve().parents[1]
DOC_FILES = sorted((ROOT / "docs").glob("*.md")) + [ROOT / "README.md"]

SCENE_SIZE = (16, 12)          # whole lua scenes render at this size, 1 spp
SHELL_WIDTH = 32               # shell renders: --size scaled to this width
SHELL_MAX_SPP = 4

# What the docs' lua fragments take as given: a scene root with a ball in it, a ring and a
# light (docs/animation.md's "heart of spin.lua", the render calls of docs/integrators.md and
# the lens options of docs/gr-api.md).
STAGE = """\
root = gr.node('root')
ball = gr.sphere('ball')
root:add_child(ball)
ring = gr.node('ring')
root:add_child(ring)
light = gr.light({3, 6, 4}, {0.9, 0.9, 0.9}, {1, 0, 0})
"""
STAGE_NAMES = ("root", "ball", "ring", "light")
TRIVIAL_RENDER = ("gr.render(gr.node('docs_test'), 'docs_test.png', 4, 4, {0, 0, 0}, {0, 0, -1}, "
                  "{0, 1, 0}, 50, {0, 0, 0}, {})\n")

# Commands of console blocks that are not run here, by how they start.
NOT_RUN_COMMANDS = {
    "./install.sh": "installs Debian packages with apt-get and rebuilds; the test runs in the install it made",
    "RT_NATIVE=1 ./install.sh": "rebuilds the core for this machine's CPU",
    "python3 -m pytest": "runs the test suite this test is part of",
    "clang-format -i": "rewrites the C++ sources in place (.ci/run checks their layout)",
    "python3 -m ruff": "lints the checkout (.ci/run runs it)",
}

LANGS = {"lua", "python", "console", "sh", "bash", "shell", "toml", "obj", "text"}
NOT_RUN = re.compile(r"<!--\s*not run:\s*(.*?)\s*-->")
NAMED = re.compile(r"^(?:--|#)\s*([\w./-]+\.(?:lua|obj)):")


@dataclass
class Block:
    path: Path
    line: int              # 1-based line of the opening fence (of the first line if indented)
    lang: str
    text: str
    not_run: str | None    # the reason given by a <!-- not run: ... --> mark

    @property
    def id(self) -> str:
        return f"{self.path.relative_to(ROOT)}:{self.line}"

    @property
    def name(self) -> str | None:
        """The file this block is, when its first line names one."""
        m = NAMED.match(self.text)
        return m.group(1) if m else None


def _mark_before(lines: list[str], i: int) -> str | None:
    """The reason of a not-run mark among the comment lines just above line i."""
    j = i - 1
    while j >= 0 and (not lines[j].strip() or lines[j].lstrip().startswith("<!--")):
        m = NOT_RUN.search(lines[j])
        if m:
            return m.group(1)
        j -= 1
    return None


def extract(path: Path) -> list[Block]:
    """The fenced blocks of a markdown file, and for README.md its indented blocks too."""
    lines = path.read_text(encoding="utf-8").splitlines()
    blocks = []
    i = 0
    prev_blank = True
    while i < len(lines):
        line = lines[i]
        fence = re.match(r"^\s*(`{3,}|~{3,})\s*([\w+-]*)", line)
        if fence:
            marker, lang = fence.group(1), fence.group(2).lower()
            j = i + 1
            while j < len(lines) and not lines[j].strip().startswith(marker):
                j += 1
            blocks.append(Block(path, i + 1, lang, "\n".join(lines[i + 1:j]) + "\n", _mark_before(lines, i)))
            i = j + 1
            prev_blank = False
            continue
        if path.name == "README.md" and prev_blank and line.startswith("    ") and line.strip():
            j = i
            while j < len(lines) and (lines[j].startswith("    ") or not lines[j].strip()):
                j += 1
            while not lines[j - 1].strip():
                j -= 1
            text = "\n".join(x[4:] for x in lines[i:j]) + "\n"
            blocks.append(Block(path, i + 1, "sh", text, _mark_before(lines, i)))
            i = j
            continue
        prev_blank = not line.strip()
        i += 1
    return blocks


BLOCKS = [b for p in DOC_FILES for b in extract(p)]


def named_files() -> dict[str, str]:
    files: dict[str, str] = {}
    for b in BLOCKS:
        if b.name:
            assert b.name not in files, f"{b.id}: a second block named {b.name}"
            files[b.name] = b.text
    return files


NAMED_FILES = named_files()


def params(langs: set[str]):
    out = []
    for b in BLOCKS:
        if b.lang not in langs:
            continue
        marks = []
        if b.lang in {"python", "console", "sh", "bash", "shell"}:
            marks.append(pytest.mark.slow)      # subprocesses, renders of whole scenes, Dask
        out.append(pytest.param(b, id=b.id, marks=marks))
    return out


REMOTE = re.compile(r"\b(?:tcp|tls|ws|wss|https?)://(?!127\.|localhost\b|\[::1\])[\w.-]+")


def skip_if_marked(block: Block):
    if block.not_run is not None:
        pytest.skip(f"not run: {block.not_run}")
    # This machine talks to no other; a block that would (a Dask scheduler's address) is
    # never run, even once: it must carry a not-run mark.
    remote = REMOTE.search(block.text)
    assert not remote, f"{block.id}: reaches {remote.group(0)}; mark it <!-- not run: ... --> instead"


# --- workspaces -------------------------------------------------------------------------------

def make_workspace(dest: Path) -> Path:
    """A stand-in for the repository root: scenes/ and tests/refs/ copied, the named files."""
    shutil.copytree(ROOT / "scenes", dest / "scenes", ignore=shutil.ignore_patterns("out", ".rt-cache"))
    shutil.copytree(ROOT / "tests" / "refs", dest / "tests" / "refs")
    for name, text in NAMED_FILES.items():
        for folder in (dest, dest / "scenes"):
            (folder / name).parent.mkdir(parents=True, exist_ok=True)
            (folder / name).write_text(text, encoding="utf-8")
    return dest


@pytest.fixture(scope="module")
def lua_workspace(tmp_path_factory):
    return make_workspace(tmp_path_factory.mktemp("docs-lua"))


@pytest.fixture
def workspace(tmp_path, monkeypatch):
    ws = make_workspace(tmp_path / "ws")
    monkeypatch.chdir(ws)
    return ws


# --- lua --------------------------------------------------------------------------------------

def _code(text: str) -> str:
    """Lua text without its comments and string literals (for looking at names)."""
    text = re.sub(r"--[^\n]*", "", text)
    return re.sub(r"'[^'\n]*'|\"[^\"\n]*\"", "''", text)


def is_whole_scene(text: str) -> bool:
    code = _code(text)
    if not re.search(r"\bgr\.render\s*\(", code):
        return False
    for name in STAGE_NAMES:
        used = re.search(rf"(?<![.:\w]){name}\b", code)
        defined = re.search(rf"(?<![.:\w]){name}\s*=(?!=)", code)
        if used and not defined:
            return False
    return True


@pytest.mark.parametrize("block", params({"lua"}))
def test_lua_block(block: Block, lua_workspace, monkeypatch):
    skip_if_marked(block)
    import raytracer

    monkeypatch.chdir(lua_workspace)
    stem = f"doc_{block.path.stem.replace('-', '_')}_{block.line}"
    scene = lua_workspace / "scenes" / f"{stem}.lua"
    if is_whole_scene(block.text):
        scene.write_text(block.text, encoding="utf-8")
        with warnings.catch_warnings():
            # A docs scene draws all it makes (a forgotten add_child warns: tests/test_unreached.py).
            warnings.simplefilter("error", SceneWarning)
            loaded = raytracer.load(scene)
        assert len(loaded) >= 1
        for index in range(len(loaded)):
            img = raytracer.render(loaded, index=index, size=SCENE_SIZE, spp=1)
            assert img.shape == (SCENE_SIZE[1], SCENE_SIZE[0], 3)
    else:
        scene.write_text(STAGE + block.text + TRIVIAL_RENDER, encoding="utf-8")
        with warnings.catch_warnings():
            # The trivial render draws none of STAGE's or the fragment's geometry.
            warnings.simplefilter("ignore", SceneWarning)
            raytracer.load(scene)


# --- toml and obj -----------------------------------------------------------------------------

@pytest.mark.parametrize("block", params({"toml"}))
def test_manifest_block(block: Block, lua_workspace):
    skip_if_marked(block)
    from raytracer.batch.manifest import load_manifest

    path = lua_workspace / "scenes" / "batch" / f"doc_{block.line}.toml"
    path.write_text(block.text, encoding="utf-8")
    manifest = load_manifest(path)
    assert manifest.jobs


@pytest.mark.parametrize("block", params({"obj"}))
def test_obj_block(block: Block, lua_workspace, monkeypatch):
    skip_if_marked(block)
    import raytracer

    assert block.name, f"{block.id}: an obj block names its file on its first line ('# NAME.obj: ...')"
    monkeypatch.chdir(lua_workspace)
    scene = lua_workspace / "scenes" / f"doc_obj_{block.line}.lua"
    scene.write_text(f"m = gr.mesh('m', '{block.name}')\n"
                     "gr.render(m, 'o.png', 8, 8, {0.3, 0.3, 4}, {0, 0, -1}, {0, 1, 0}, 40, {0.2, 0.2, 0.2},\n"
                     "          {gr.light({3, 4, 5}, {0.8, 0.8, 0.8}, {1, 0, 0})})\n", encoding="utf-8")
    img = raytracer.render(scene)
    assert img.shape == (8, 8, 3)


# --- python -----------------------------------------------------------------------------------

@pytest.mark.parametrize("block", params({"python"}))
def test_python_block(block: Block, workspace):
    skip_if_marked(block)
    namespace: dict = {"__name__": "__docs__"}
    before = [b for b in BLOCKS if b.path == block.path and b.lang == "python" and b.line < block.line
              and b.not_run is None]
    try:
        for b in [*before, block]:
            exec(compile(b.text, b.id, "exec"), namespace)
    finally:
        # Dask clients before their clusters: no worker processes outlive the block.
        made = [v for v in namespace.values() if type(v).__module__.startswith("distributed")]
        for v in sorted(made, key=lambda v: type(v).__name__ != "Client"):
            if hasattr(v, "close"):
                v.close()


# --- shell ------------------------------------------------------------------------------------

@dataclass
class Command:
    text: str                  # as shown, without the prompt and the trailing comment
    comment: str
    output: list[str]          # the lines shown after it (console blocks)


def _split_comment(line: str) -> tuple[str, str]:
    """A command line and its trailing # comment (a # outside quotes, after a space)."""
    quote = None
    for i, ch in enumerate(line):
        if quote:
            if ch == quote:
                quote = None
        elif ch in "'\"":
            quote = ch
        elif ch == "#" and (i == 0 or line[i - 1].isspace()):
            return line[:i].rstrip(), line[i + 1:].strip()
    return line.rstrip(), ""


def parse_commands(block: Block) -> list[Command]:
    lines = block.text.splitlines()
    prompt = any(x.startswith("$") for x in lines)
    commands: list[Command] = []
    pending = ""
    for line in lines:
        if prompt and not line.startswith("$"):
            if commands:
                commands[-1].output.append(line)
            continue
        body = line[1:].strip() if prompt else line.strip()
        if not body and not pending:
            continue
        if body.endswith("\\"):
            pending += body[:-1] + " "
            continue
        text, comment = _split_comment(pending + body)
        pending = ""
        if text:
            commands.append(Command(text, comment, []))
    return commands


def _shrink_size(m: re.Match) -> str:
    w, h = int(m.group(1)), int(m.group(2))
    return f"--size {SHELL_WIDTH}x{max(1, round(SHELL_WIDTH * h / w))}"


def shrink(cmd: str) -> str:
    """An rt render command at a small size and few samples (batch, diff, info as they are)."""
    words = cmd.split()
    if words[:1] == ["rt"]:
        rest = words[1:]
    elif words[:3] == ["python3", "-m", "raytracer"]:
        rest = words[3:]
    else:
        return cmd
    if not rest or rest[0] in {"batch", "diff", "info", "explain"} or {"--version", "-h", "--help"} & set(rest):
        return cmd
    cmd = re.sub(r"(?<![\w-])--spp\s+(\d+)", lambda m: f"--spp {min(int(m.group(1)), SHELL_MAX_SPP)}", cmd)
    if re.search(r"(?<![\w-])--size\s+\d+[xX]\d+", cmd):
        return re.sub(r"(?<![\w-])--size\s+(\d+)[xX](\d+)", _shrink_size, cmd)
    head = "rt" if words[0] == "rt" else "python3 -m raytracer"
    return cmd.replace(head, f"{head} --size {SHELL_WIDTH}x{SHELL_WIDTH * 3 // 4}", 1)


def not_run_reason(cmd: str) -> str | None:
    for start, reason in NOT_RUN_COMMANDS.items():
        if cmd == start or cmd.startswith(start + " "):
            return reason
    return None


def _shown_lines_to_check(output: list[str]) -> list[str]:
    """The output lines shown that should come out the same here: no measurements in them."""
    keep = []
    for line in output:
        norm = " ".join(line.split())
        if not norm or "..." in norm or re.search(r"\d\.\d|\d+[xX]\d+", norm):
            continue
        keep.append(norm)
    return keep


@pytest.fixture
def shell_env(tmp_path):
    """PATH with this install's rt and python3 first, a fixed terminal width for usage texts."""
    bin_dir = tmp_path / "bin"
    bin_dir.mkdir()
    # A wrapper, not a symlink: a venv's Python finds its pyvenv.cfg beside the path it is
    # run by, so a link in another folder would run the base interpreter without the venv.
    (bin_dir / "python3").write_text(f'#!/bin/sh\nexec {shlex.quote(sys.executable)} "$@"\n')
    (bin_dir / "python3").chmod(0o755)
    rt = Path(sys.executable).parent / "rt"
    if rt.exists():
        (bin_dir / "rt").symlink_to(rt)
    else:
        (bin_dir / "rt").write_text(f'#!/bin/sh\nexec {shlex.quote(sys.executable)} -m raytracer "$@"\n')
        (bin_dir / "rt").chmod(0o755)
    env = {k: v for k, v in os.environ.items() if not k.startswith("RT_")}
    env["PATH"] = f"{bin_dir}{os.pathsep}{env.get('PATH', '')}"
    env["COLUMNS"] = "80"        # the width the docs show usage texts at
    return env


def make_placeholders(ws: Path):
    """README's scene.lua, ref.png and out.png."""
    import raytracer

    (ws / "scene.lua").write_text(NAMED_FILES["tiny.lua"], encoding="utf-8")
    raytracer.render(ws / "scene.lua", size=(32, 24), output=ws / "ref.png")
    raytracer.render(ws / "scene.lua", size=(32, 24), spp=4, output=ws / "out.png")


@pytest.mark.parametrize("block", params({"console", "sh", "bash", "shell"}))
def test_shell_block(block: Block, workspace, shell_env):
    skip_if_marked(block)
    if block.path.name == "README.md":
        make_placeholders(workspace)
    commands = parse_commands(block)
    assert commands, f"{block.id}: no command in the block"
    skipped, ran = [], 0
    last_rc = None
    for c in commands:
        if c.text == "echo $?":
            assert c.output and c.output[0].strip().isdigit(), f"{block.id}: echo $? shows no status"
            assert last_rc == int(c.output[0]), f"{block.id}: the last command exited {last_rc}, the doc says {c.output[0]}"
            continue
        expected = {0}
        m = re.search(r"\bexits? (\d+)\b", c.comment)
        if m:
            expected.add(int(m.group(1)))
        nxt = commands[commands.index(c) + 1] if c is not commands[-1] else None
        if nxt is not None and nxt.text == "echo $?" and nxt.output and nxt.output[0].strip().isdigit():
            expected = {int(nxt.output[0])}
        parts = [p.strip() for p in c.text.split(" && ")]
        run_parts = []
        for p in parts:
            reason = not_run_reason(p)
            if reason:
                skipped.append(f"{p!r}: {reason}")
            else:
                run_parts.append(shrink(p))
        if not run_parts:
            continue
        script = "set -o pipefail\n" + " && ".join(run_parts)
        proc = subprocess.run(["bash", "-c", script], cwd=workspace, env=shell_env, capture_output=True,
                              text=True, timeout=300)
        ran += 1
        last_rc = proc.returncode
        shown = " ".join(run_parts)
        assert proc.returncode in expected, (
            f"{block.id}: `{shown}` exited {proc.returncode}, expected {sorted(expected)}\n"
            f"stdout:\n{proc.stdout[-3000:]}\nstderr:\n{proc.stderr[-3000:]}")
        printed = {" ".join(x.split()) for x in (proc.stdout + proc.stderr).splitlines()}
        for want in _shown_lines_to_check(c.output):
            assert want in printed, (f"{block.id}: `{shown}` did not print the line the doc shows:\n  {want}\n"
                                     f"it printed:\n{proc.stdout[-3000:]}{proc.stderr[-3000:]}")
    if not ran:
        pytest.skip("not run: " + "; ".join(skipped))


# --- the blocks themselves ------------------------------------------------------------------

def test_every_block_has_a_known_language():
    bad = [f"{b.id}: ```{b.lang}" for b in BLOCKS if b.lang not in LANGS]
    assert not bad, ("fenced blocks need a language this test knows (" + ", ".join(sorted(LANGS)) + "), "
                     "or ```text for what is not code:\n" + "\n".join(bad))


def test_not_run_marks_are_rare():
    marked = [b for b in BLOCKS if b.not_run is not None]
    assert len(marked) <= 6, "\n".join(f"{b.id}: {b.not_run}" for b in marked)
