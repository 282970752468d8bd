"""Reconstruction filters by name (the weights themselves are ext/film/filter.h):
`--filter NAME[:RADIUS]` and the options table's `filter='NAME[:RADIUS]'`.

| name | profile f(x) on [-r, r] | default radius (pixels) |
|---|---|---|
| box | 1 | 0.5 (each sample counts for the pixel it lies in: the classic mean) |
| tent | 1 - abs(x)/r | 1 |
| gaussian | exp(-x^2 / 2s^2) - exp(-r^2 / 2s^2), s = r/3 | 1.5 |
| mitchell | Mitchell-Netravali, B = C = 1/3, stretched from [-2, 2] to [-r, r] | 2 |
The 2-D weight is f(dx) f(dy), each profile scaled to integrate to 1.
"""
from __future__ import annotations

import difflib
import re
from dataclasses import dataclass

from raytracer import _core

FILTERS = _core.filter_radius          # name -> default radius (ext/film/filter.h)
MAX_RADIUS = _core.MAX_FILTER_RADIUS


@dataclass(frozen=True)
class FilterSpec:
    name: str = "box"
    radius: float = 0.5

    @property
    def kind(self) -> _core.FilterKind:
        return _core.FilterKind[self.name]

    def __str__(self) -> str:
        return f"{self.name}:{self.radius:g}"


DEFAULT_FILTER = FilterSpec("box", 0.5)


def parse_filter(text: str) -> FilterSpec:
    """'NAME' or 'NAME:RADIUS' -> FilterSpec; ValueError with a one-line reason otherwise."""
    m = re.fullmatch(r"\s*([A-Za-z]+)\s*(?::\s*([^\s]+)\s*)?", text)
    names = ", ".join(FILTERS)
    if not m:
        raise ValueError(f"a filter NAME or NAME:RADIUS expected ({names}), got '{text}'")
    name = m.group(1).lower()
    if name not in FILTERS:
        close = difflib.get_close_matches(name, FILTERS, n=1)
        hint = f" (did you mean '{close[0]}'?)" if close else ""
        raise ValueError(f"a filter name ({names}) expected, got '{m.group(1)}'{hint}")
    radius = FILTERS[name]
    if m.group(2) is not None:
        try:
            radius = float(m.group(2))
        except ValueError:
            radius = float("nan")
        if not (0 < radius <= MAX_RADIUS):
            raise ValueError(f"a filter radius in pixels, above 0 and at most {MAX_RADIUS:g}, expected, "
                             f"got '{m.group(2)}'")
    return FilterSpec(name, radius)
