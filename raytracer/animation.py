"""Animation: the globals a scene script reads, frame ranges and per-frame file names.

A script sees `frame` (the frame number, an integer), `frames` (how many frames the
animation has) and `time` (seconds: (frame - 1) / fps, so the first frame is at 0). A plain
`rt scene.lua` is frame 1 of 1, at time 0.
"""
from __future__ import annotations

import re
from concurrent.futures import ThreadPoolExecutor

from raytracer.errors import RtError
from raytracer.imageio.write import write_image

DEFAULT_FPS = 24.0
_RANGE = re.compile(r"\s*(\d+)\s*(?:-\s*(\d+)\s*)?")
FRAME_PATTERN = re.compile(r"%0?(\d*)d")


def frame_globals(frame: int, frames: int = 1, fps: float = DEFAULT_FPS) -> dict:
    return {"frame": int(frame), "frames": int(frames), "time": (int(frame) - 1) / float(fps)}


def parse_frames(text: str) -> range:
    """'1-120' -> range(1, 121); '7' -> range(7, 8). A range, not a list: `--frames
    1-1000000000` takes no memory before its first frame renders (issue 14, class 6)."""
    m = _RANGE.fullmatch(text)
    if not m:
        raise RtError(f"--frames: expected FIRST-LAST or N (like 1-120), got '{text}'")
    first = int(m.group(1))
    last = int(m.group(2)) if m.group(2) else first
    if last < first:
        raise RtError(f"--frames: the last frame must not come before the first, got '{text}'")
    return range(first, last + 1)


def frame_output(pattern: str, frame: int, animated: bool) -> str:
    """The file of one frame: a printf-style %d / %04d in the name is the frame number.
    Without one, an animation of several frames gets _NNNN (4 digits) before the suffix."""
    if FRAME_PATTERN.search(pattern):
        return FRAME_PATTERN.sub(lambda m: f"{frame:0{m.group(1) or 1}d}", pattern, count=1)
    if not animated:
        return pattern
    stem, dot, suffix = pattern.rpartition(".")
    return f"{stem}_{frame:04d}.{suffix}" if dot else f"{pattern}_{frame:04d}"


class FrameWriter:
    """Writes a frame's images on a helper thread while the next frame renders (PNG
    encoding takes about a fifth of a 512x512 frame's render time; zlib releases the GIL).
    One write is in flight at a time; wait() re-raises its error. Without `background` it
    writes at once."""

    def __init__(self, background: bool):
        self.pool = ThreadPoolExecutor(max_workers=1) if background else None
        self.pending = None

    def write(self, name: str, image, metadata: dict, then=None, **write_kw) -> None:
        """write_image(name, image, metadata=metadata, **write_kw), then `then()`."""
        def job():
            write_image(name, image, metadata=metadata, **write_kw)
            if then:
                then()
        if self.pool is None:
            job()
            return
        self.wait()
        self.pending = self.pool.submit(job)

    def wait(self) -> None:
        if self.pending is not None:
            pending, self.pending = self.pending, None
            pending.result()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        try:
            self.wait()
        finally:
            if self.pool is not None:
                self.pool.shutdown()
