"""`rt --watch SCENE`: render, then render again whenever the scene or any file it read
changes (its Lua modules, meshes, textures, files read with io.open), until Ctrl-C.

Each render writes its image as passes finish (a preview of the passes done, then the
finished image), so a long render shows up at once. A version of the scene with an error
prints the error (one line, as `rt` always does) and keeps the last good image; the next
change is tried again. The files are watched by their folders (an editor that saves by
writing a new file and renaming it still counts as a change), through `watchfiles`."""
from __future__ import annotations

import sys
from collections.abc import Callable
from pathlib import Path

from raytracer.errors import RtError, printable

DEBOUNCE_MS = 300   # changes within this long of each other are one (an editor's save can be several)


def run(scene: str, render: Callable[[list[Path]], int], quiet: bool = False) -> int:
    """render(files) renders the scene once and puts the files it read in `files`; its exit
    status ends the watch when it is an interruption. Returns the exit status."""
    import watchfiles  # deferred: only --watch needs it

    watched = {Path(scene).resolve()}
    say = (lambda _m: None) if quiet else (lambda m: print(m, file=sys.stderr, flush=True))
    try:
        while True:
            files: list[Path] = []
            try:
                status = render(files)
                if status:
                    return status
                watched = {Path(scene).resolve(), *(Path(f).resolve() for f in files)}
                say(f"rt: watching {len(watched)} file{'s' if len(watched) != 1 else ''} for changes (Ctrl-C stops)")
            except RtError as e:
                line = printable(str(e))
                print(line if e.path is not None else f"rt: {line}", file=sys.stderr, flush=True)
                say("rt: the last good image is kept; watching for a fix (Ctrl-C stops)")
            wait_for_change(watchfiles, watched)
            say("rt: changed; rendering again")
    except KeyboardInterrupt:
        say("rt: stopped watching")
        return 0


def wait_for_change(watchfiles, files: set[Path]) -> None:
    """Returns once one of `files` is written, created, replaced or removed."""
    folders = sorted({str(f.parent) for f in files if f.parent.is_dir()})
    names = {str(f) for f in files}

    def ours(_change, path: str) -> bool:
        return str(Path(path).resolve()) in names or path in names

    for _ in watchfiles.watch(*folders, watch_filter=ours, debounce=DEBOUNCE_MS, recursive=False):
        return
