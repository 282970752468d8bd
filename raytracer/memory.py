"""How much memory rt may still take, and the one-line refusal when a render, a texture or a
batch would need more (issue 14, class 6; docs/cli.md, "Memory").

What rt estimates it needs is compared before anything big is allocated with the least of:
- `MemAvailable` of /proc/meminfo (what the machine can give without swapping),
- the address-space limit (`ulimit -v`, RLIMIT_AS) less what this process already maps,
- a cgroup's memory.max less its memory.current (a container's limit),
- `RT_MEMORY_LIMIT` (bytes, or with a K, M, G or T suffix: `RT_MEMORY_LIMIT=4G`).
An allocation that fails all the same (MemoryError, std::bad_alloc) is reported as the same
kind of one line by the command (raytracer/cli.py), never as a traceback."""
from __future__ import annotations

import os
import re
import resource

from raytracer.errors import RtError

ENV = "RT_MEMORY_LIMIT"
_SIZE = re.compile(r"\s*(\d+(?:\.\d*)?)\s*([kmgt]?)i?b?\s*", re.IGNORECASE)
_UNITS = {"": 1, "k": 1 << 10, "m": 1 << 20, "g": 1 << 30, "t": 1 << 40}
UNLIMITED = 1 << 62


def parse_size(text: str) -> int:
    """'4G' -> 4 GiB in bytes; '1500000000' -> bytes; K, M, G, T are powers of 1024."""
    m = _SIZE.fullmatch(text)
    if not m:
        raise RtError(f"{ENV}: a size in bytes expected (like 4G, 512M or 2000000000), got '{text}'")
    return int(float(m.group(1)) * _UNITS[m.group(2).lower()])


def _meminfo_available() -> int | None:
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    return None


def _address_space_left() -> int | None:
    soft, _ = resource.getrlimit(resource.RLIMIT_AS)
    if soft == resource.RLIM_INFINITY:
        return None
    mapped = 0
    try:
        with open("/proc/self/status") as f:
            for line in f:
                if line.startswith("VmSize:"):
                    mapped = int(line.split()[1]) * 1024
                    break
    except (OSError, ValueError, IndexError):
        pass
    return max(0, soft - mapped)


def _cgroup_left() -> int | None:
    try:
        with open("/proc/self/cgroup") as f:
            rel = next((line.strip().split(":", 2)[2] for line in f if line.startswith("0::")), None)
        if rel is None:
            return None
        base = "/sys/fs/cgroup" + rel.rstrip("/")
        with open(base + "/memory.max") as f:
            limit = f.read().strip()
        if limit == "max":
            return None
        with open(base + "/memory.current") as f:
            current = int(f.read().strip())
        return max(0, int(limit) - current)
    except (OSError, ValueError, IndexError, StopIteration):
        return None


def available() -> tuple[int, str]:
    """(bytes rt may still take, which limit says so: named in the messages)."""
    limits = []
    env = os.environ.get(ENV)
    if env:
        limits.append((parse_size(env), ENV))
    for value, what in ((_address_space_left(), "ulimit -v"), (_cgroup_left(), "cgroup memory.max"),
                        (_meminfo_available(), "MemAvailable in /proc/meminfo")):
        if value is not None:
            limits.append((value, what))
    return min(limits) if limits else (UNLIMITED, "no limit")


def gib(n: float) -> str:
    """Bytes as a short size: '1.5 GiB', '340 MiB'."""
    if n >= 1 << 30:
        return f"{n / 2**30:.1f} GiB"
    return f"{max(n, 0) / 2**20:.0f} MiB"


def refusal(need: float, what: str) -> str | None:
    """The one-line reason `what` cannot be done in the memory left, or None if it fits:
    '{what} needs about N GiB, more than the M GiB of memory available (LIMIT)'."""
    have, source = available()
    if need <= have:
        return None
    return f"{what} needs about {gib(need)}, more than the {gib(have)} of memory available ({source})"


def check(need: float, what: str, path: str | None = None, line: int | None = None) -> None:
    """Raise RtError (at path:line, if given) when `what` needs more memory than is left."""
    message = refusal(need, what)
    if message:
        raise RtError(message, path, line)


def out_of_memory_message(e: BaseException) -> str:
    """The command's one line for an allocation that failed all the same (MemoryError; the
    core's std::bad_alloc arrives as one)."""
    have, source = available()
    detail = str(e).strip()
    detail = f" ({detail})" if detail and detail != "std::bad_alloc" else ""
    return (f"out of memory{detail}: an allocation failed with {gib(have)} of memory available ({source}); "
            "a smaller image, texture or batch needs less")
