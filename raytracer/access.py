"""What a scene may read and write (docs/cli.md, "What a scene may read and write"): one
policy, on the model of POV-Ray's I/O restrictions, that every file a scene names goes
through: meshes, textures, bump and normal maps, environment images, require / dofile,
io.open / io.lines, and the output names of gr.render.

A name is judged by where it really points: `..` and symbolic links are resolved
(os.path.realpath) before its containment is checked, and a name that points outside is
refused whether or not a file is there, so a scene cannot probe other folders.

- **Read**: the scene's own folder, the folders of the Lua files it loaded, the current
  directory, the asset search path (--asset-path, $RT_ASSET_PATH) and each --allow-read DIR.
- **Write** (the names gr.render gives): the current directory, the scene's own folder and
  each --allow-write DIR. A name the user gives (-o, --preview, a manifest's `output`,
  render(output=...)) is written wherever it points: the user chose it, not the scene.

An `Access` is plain, picklable data with absolute, resolved folders, made where the command
runs: a Dask worker gets the client's (its current directory is the client's too)."""
from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

from raytracer.errors import RtError, SceneError

_SHOWN = 80   # a name longer than this is shown as its first 77 characters and '...'
TOKEN_CHARS = 16   # a message quotes at most this much of a file's text, then '...' (as ext/shapes/mesh.cpp)

# How each kind of caller widens the policy, for the messages.
_HOW = {"rt": ("rt --allow-read DIR allows it", "rt -o OUT or rt --allow-write DIR allows it"),
        "rt batch": ("rt batch --allow-read DIR (or the job's asset_path) allows it",
                     "the job's output or rt batch --allow-write DIR allows it"),
        "python": ("allow_read=[DIR] allows it", "render(output=...) writes anywhere")}


def real(path: str | Path) -> str:
    """The absolute path with every symbolic link and `..` resolved (the file itself need
    not exist). A name no file can have (a NUL byte) is only made absolute and normalised."""
    try:
        return os.path.realpath(os.fspath(path))
    except ValueError:
        return os.path.normpath(os.path.abspath(os.fspath(path)))


def inside(path: str, folders) -> bool:
    """Whether the resolved `path` is one of the resolved `folders` or inside one."""
    return any(path == f or path.startswith(f.rstrip(os.sep) + os.sep) for f in folders)


def shown(name: str) -> str:
    return name if len(name) <= _SHOWN else name[:_SHOWN - 3] + "..."


def token(text: str) -> str:
    """A piece of a file's text as a message quotes it: its first TOKEN_CHARS characters,
    then '...' if there was more (control characters are escaped where the line is printed)."""
    return text if len(text) <= TOKEN_CHARS else text[:TOKEN_CHARS] + "..."


def _folders(paths, flag: str) -> tuple[str, ...]:
    if isinstance(paths, (str, os.PathLike)):
        raise RtError(f"{flag}: a list of folders expected, got the single name {str(paths)!r}")
    out = []
    for p in paths or ():
        if not isinstance(p, (str, os.PathLike)) or not os.path.isdir(p):
            raise RtError(f"{flag}: a folder expected, got {str(p)!r}"
                          + (" (no such folder)" if isinstance(p, (str, os.PathLike)) else ""))
        out.append(real(p))
    return tuple(dict.fromkeys(out))


@dataclass(frozen=True)
class Access:
    """The policy of one command: the folders the user added, and the current directory."""
    allow_read: tuple[str, ...] = ()
    allow_write: tuple[str, ...] = ()
    cwd: str = ""
    by: str = "rt"                 # who made it: 'rt', 'rt batch' or 'python' (the messages' hint)

    @classmethod
    def make(cls, allow_read=None, allow_write=None, *, by: str = "rt") -> Access:
        return cls((), (), real(os.getcwd()), by).widened(allow_read, allow_write)

    def widened(self, read=None, write=None) -> Access:
        """This policy with more folders (each must be a folder)."""
        flags = ("--allow-read", "--allow-write") if self.by != "python" else ("allow_read", "allow_write")
        return Access(tuple(dict.fromkeys([*self.allow_read, *_folders(read, flags[0])])),
                      tuple(dict.fromkeys([*self.allow_write, *_folders(write, flags[1])])), self.cwd, self.by)

    def reads(self, scene: str | Path, asset_path=()) -> Reads:
        return Reads(self, scene, asset_path)

    def write_folders(self, scene: str | Path) -> list[str]:
        return list(dict.fromkeys([self.cwd, real(Path(scene).parent), *self.allow_write]))

    def check_write(self, name: str, scene: str | Path, where, fn: str = "gr.render") -> None:
        """Refuse an output name the scene gave that points outside the folders it may write.
        A relative name is taken from the current directory (as the file is written)."""
        target = real(name if os.path.isabs(name) else os.path.join(self.cwd, name))
        folders = self.write_folders(scene)
        if not inside(target, folders):
            raise SceneError(f"{fn}: {_named(name, target)} is outside the folders this scene may write "
                             f"({', '.join(folders)}); {_HOW[self.by][1]}", where.path, where.line)


def default(access: Access | None, by: str = "python") -> Access:
    """`access`, or the policy with no folders added, made now (the current directory now)."""
    return access if access is not None else Access.make(by=by)


def _named(name: str, target: str) -> str:
    """'name', and the file it really is when the name does not say it (relative, `..`,
    a symbolic link)."""
    return f"'{shown(name)}'" + ("" if name == target else f" ({shown(target)})")


class Reads:
    """The folders one run of one scene script may read; grows by the folder of each Lua
    file the script loads."""

    def __init__(self, access: Access, scene: str | Path, asset_path=()):
        self.access = access
        cwd = access.cwd or real(os.getcwd())
        self.folders = list(dict.fromkeys([real(Path(scene).parent), cwd, *(real(d) for d in asset_path),
                                           *access.allow_read]))

    def add(self, folder: str | Path) -> None:
        f = real(folder)
        if f not in self.folders:
            self.folders.append(f)

    def allows(self, path: str | Path) -> bool:
        return inside(real(path), self.folders)

    def refusal(self, fn: str, name: str, target: str, where) -> SceneError:
        return SceneError(f"{fn}: {_named(name, target)} is outside the folders this scene may read "
                          f"({', '.join(self.folders)}); {_HOW[self.access.by][0]}", where.path, where.line)

    def check(self, fn: str, name: str, path: str | Path, where) -> None:
        """Refuse reading `path` (what `name` led to) unless it is inside the folders."""
        if not self.allows(path):
            raise self.refusal(fn, name, real(path), where)

    def first(self, fn: str, name: str, candidates, where) -> Path | None:
        """The first of `candidates` that is a file inside the folders, or None. A candidate
        outside is never looked at; when none is found and one was outside, that one is
        refused (so the scene learns nothing about folders it may not read)."""
        refused = None
        for c in candidates:
            if not self.allows(c):
                refused = refused or c
                continue
            try:
                if Path(c).is_file():
                    return Path(c)
            except (OSError, ValueError):
                continue
        if refused is not None:
            raise self.refusal(fn, name, real(refused), where)
        return None
