"""Silhouette, boundary and crease lines found from the ray-traced image (npr's outline).

The core traces a geometry buffer for the render's camera at SUB x SUB rays a pixel, each
through the lens centre (`_core.primary_hits`: distance, point, shading normal, direction
and which solid). Between each two neighbouring rays, across and down, there is an edge
where
- the solids differ (a silhouette against the background or another object, the boundary
  between two objects), or
- the surface's normal turns by more than the crease angle (a crease), or
- the depth jumps (a fold of one object over itself, as a torus's inner rim): each hit's
  tangent plane predicts where the other ray would meet the surface, and the better of the
  two predictions misses by more than DEPTH_TOLERANCE of the distance. A flat floor seen
  at a grazing angle is predicted exactly, a crease nearly, a fold not at all.

An edge lies halfway between its two rays. A ray is inked when it lies within width / 2
pixels of an edge, and a pixel's line coverage is the share of its rays inked: lines of the
requested width, anti-aliased by the sub-pixel rays."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from raytracer import _core

SUB = 4                  # rays a pixel across and down
DEPTH_TOLERANCE = 0.02   # a depth jump, as a share of the distance, that is an edge


@dataclass
class Geometry:
    """The geometry buffer at SUB x SUB rays a pixel: arrays (H * SUB, W * SUB, ...)."""
    t: np.ndarray
    p: np.ndarray
    normal: np.ndarray
    direction: np.ndarray
    solid: np.ndarray

    def hit_fraction(self) -> np.ndarray:
        """(H, W): the share of each pixel's rays that hit something."""
        h, w = self.solid.shape
        return (self.solid >= 0).reshape(h // SUB, SUB, w // SUB, SUB).mean(axis=(1, 3)).astype(np.float32)


def geometry(scene: _core.Scene, camera: dict, width: int, rows: tuple[int, int], time: float = 0.0,
             threads: int = 0) -> Geometry:
    """The geometry buffer of pixel rows rows[0] .. rows[1] - 1 (of an image `width` wide)."""
    xs = ((np.arange(width * SUB) + 0.5) / SUB).astype(np.float32)
    ys = ((np.arange(rows[0] * SUB, rows[1] * SUB) + 0.5) / SUB).astype(np.float32)
    film = np.stack(np.meshgrid(xs, ys), axis=-1).reshape(-1, 2)
    g = _core.primary_hits(scene, camera, film, time, threads)
    shape = (len(ys), width * SUB)
    return Geometry(g["t"].reshape(shape), g["p"].reshape(*shape, 3), g["normal"].reshape(*shape, 3),
                    g["direction"].reshape(*shape, 3), g["solid"].reshape(shape))


def _pair_edges(g: Geometry, a, b, cos_crease: float) -> np.ndarray:
    """Edges between the rays at index a and their neighbours at index b (slices)."""
    sa, sb = g.solid[a], g.solid[b]
    edge = sa != sb
    same = (sa == sb) & (sa >= 0)
    na, nb = g.normal[a], g.normal[b]

    def dot(u, v):
        return u[..., 0] * v[..., 0] + u[..., 1] * v[..., 1] + u[..., 2] * v[..., 2]
    edge |= same & (dot(na, nb) < cos_crease)
    dp = g.p[b] - g.p[a]
    with np.errstate(divide="ignore", invalid="ignore"):
        ea = np.abs(dot(na, dp)) / np.abs(dot(na, g.direction[b]))
        eb = np.abs(dot(nb, dp)) / np.abs(dot(nb, g.direction[a]))
        jump = np.fmin(ea, eb) > DEPTH_TOLERANCE * np.minimum(g.t[a], g.t[b])
    edge |= same & jump
    return edge


def edges(g: Geometry, crease: float) -> tuple[np.ndarray, np.ndarray]:
    """(across, down): across[y, x] an edge between rays (y, x) and (y, x + 1), shape
    (H', W' - 1); down[y, x] between (y, x) and (y + 1, x), shape (H' - 1, W')."""
    c = math.cos(math.radians(crease)) if crease < 180 else -2.0   # 180: no creases
    across = _pair_edges(g, np.s_[:, :-1], np.s_[:, 1:], c)
    down = _pair_edges(g, np.s_[:-1, :], np.s_[1:, :], c)
    return across, down


def _inked_across(e: np.ndarray, n: int, radius: float) -> np.ndarray:
    """(rows, n) bool: rays within `radius` (ray spacings) of an edge of e (rows, n - 1),
    each edge halfway between rays x and x + 1."""
    rows, m = e.shape
    reach = int(math.floor(radius))
    pad = reach + 2
    # c[:, pad + i]: edges before index i (clamped beyond both ends), so a window's count is
    # a difference of two slices.
    c = np.zeros((rows, m + 1 + 2 * pad), np.int32)
    np.cumsum(e, axis=1, out=c[:, pad + 1:pad + m + 1])
    c[:, pad + m + 1:] = c[:, pad + m:pad + m + 1]
    out = np.zeros((rows, n), bool)
    for dy in range(-reach, reach + 1):
        h = math.sqrt(max(radius * radius - dy * dy, 0.0))
        lo, hi = math.ceil(0.5 - h), math.floor(0.5 + h)   # ray x is inked by edges x - hi .. x - lo
        if lo > hi:
            continue
        near = (c[:, pad + 1 - lo:pad + 1 - lo + n] - c[:, pad - hi:pad - hi + n]) > 0
        if dy >= 0:
            out[dy:] |= near[:rows - dy]
        else:
            out[:dy] |= near[-dy:]
    return out


def coverage(g: Geometry, width: float, crease: float) -> np.ndarray:
    """(H, W) float32: the share of each pixel's rays within width / 2 pixels of an edge."""
    across, down = edges(g, crease)
    hh, ww = g.solid.shape
    radius = max(0.5 * width * SUB, 0.5)   # at least the nearest ray: no line vanishes
    inked = _inked_across(across, ww, radius) | _inked_across(down.T, hh, radius).T
    return inked.reshape(hh // SUB, SUB, ww // SUB, SUB).mean(axis=(1, 3)).astype(np.float32)


def margin(width: float) -> int:
    """Pixel rows beyond a band whose rays can ink it."""
    return int(math.ceil(max(0.5 * width, 0.5 / SUB))) + 1


def draw(image: np.ndarray, cover: np.ndarray, colour) -> np.ndarray:
    """The lines over the image: each pixel mixed towards the colour by its coverage."""
    c = cover[..., None]
    return image * (1 - c) + np.asarray(colour, np.float32) * c
