"""Painterly rendering in Hertzmann's manner (A. Hertzmann, "Painterly Rendering with
Curved Brush Strokes of Multiple Sizes", SIGGRAPH 1998): npr's painterly={brush=, layers=,
seed=}.

The final image is painted in `layers` layers, the largest brush first, each brush's radius
half the one before. For a brush of radius R the reference is the image blurred by a
Gaussian of sigma BLUR * R. The canvas is cut into cells R wide; where a cell's mean colour
error (the canvas against the reference; every cell on the first layer) exceeds THRESHOLD,
a stroke starts at the cell's worst pixel, in the reference's colour there, and grows in
steps of R along the reference's contours (normal to its luminance gradient, keeping its
direction), for MIN_STROKE to MAX_STROKE points, stopping early once the reference there is
nearer the canvas than the stroke's colour. A layer's strokes are painted as round brushes
of radius R in an order drawn from `seed`: the same seed paints the same picture. Colours
are compared and painted in sRGB-encoded values (as they are seen)."""
from __future__ import annotations

import numpy as np

THRESHOLD = 0.1     # mean colour error of a cell (sRGB-encoded RGB distance) that is repainted
BLUR = 0.5          # Hertzmann's f_sigma: the reference's blur, in brush radii
MIN_STROKE, MAX_STROKE = 4, 16   # control points of a stroke
DAB_CHUNK = 1 << 21  # pixels a batch of brush dabs paints at once (memory)


def _encode(x):
    x = np.clip(x, 0, 1)
    return np.where(x <= 0.0031308, 12.92 * x, 1.055 * np.power(x, 1 / 2.4) - 0.055)


def _decode(v):
    return np.where(v <= 0.04045, v / 12.92, np.power((v + 0.055) / 1.055, 2.4))


def blur(img: np.ndarray, sigma: float) -> np.ndarray:
    """A separable Gaussian blur (edges reflected)."""
    if sigma < 0.3:
        return img.copy()
    r = max(1, int(np.ceil(3 * sigma)))
    k = np.exp(-0.5 * (np.arange(-r, r + 1) / sigma) ** 2)
    k /= k.sum()
    out = img
    for axis in (0, 1):
        pad = [(0, 0)] * img.ndim
        pad[axis] = (r, r)
        p = np.pad(out, pad, mode="reflect" if out.shape[axis] > r else "edge")
        n = out.shape[axis]
        acc = np.zeros_like(out)
        for i, w in enumerate(k):
            acc += w * np.take(p, np.arange(i, i + n), axis=axis)
        out = acc
    return out


def _gradient(lum: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Sobel derivatives of a (H, W) image along x and y."""
    p = np.pad(lum, 1, mode="edge")
    gx = (p[:-2, 2:] + 2 * p[1:-1, 2:] + p[2:, 2:]) - (p[:-2, :-2] + 2 * p[1:-1, :-2] + p[2:, :-2])
    gy = (p[2:, :-2] + 2 * p[2:, 1:-1] + p[2:, 2:]) - (p[:-2, :-2] + 2 * p[:-2, 1:-1] + p[:-2, 2:])
    return gx, gy


def _starts(err: np.ndarray, painted: np.ndarray, cell: int) -> tuple[np.ndarray, np.ndarray]:
    """Each cell's worst pixel (y, x), for the cells whose mean error exceeds THRESHOLD (or
    that are not painted yet)."""
    h, w = err.shape
    ch, cw = -(-h // cell), -(-w // cell)
    e = np.full((ch * cell, cw * cell), -1.0)
    e[:h, :w] = np.where(painted, err, np.inf)
    blocks = e.reshape(ch, cell, cw, cell).transpose(0, 2, 1, 3).reshape(ch, cw, cell * cell)
    valid = blocks >= 0
    mean = np.where(valid, blocks, 0).sum(-1) / np.maximum(valid.sum(-1), 1)
    pick = mean > THRESHOLD
    worst = blocks.argmax(-1)
    cy, cx = np.nonzero(pick)
    k = worst[cy, cx]
    return cy * cell + k // cell, cx * cell + k % cell


def _strokes(ref, canvas, painted, gx, gy, y0, x0, radius):
    """The control points (n, MAX_STROKE, 2) (x, y) of strokes from (y0, x0), and how many
    each has."""
    h, w = ref.shape[:2]
    n = len(y0)
    colour = ref[y0, x0]
    pts = np.zeros((n, MAX_STROKE, 2))
    pts[:, 0, 0], pts[:, 0, 1] = x0, y0
    count = np.ones(n, np.int64)
    alive = np.ones(n, bool)
    x, y = x0.astype(np.float64), y0.astype(np.float64)
    last = np.zeros((n, 2))
    for i in range(1, MAX_STROKE):
        xi = np.clip(np.rint(x).astype(np.int64), 0, w - 1)
        yi = np.clip(np.rint(y).astype(np.int64), 0, h - 1)
        here = ref[yi, xi]
        if i > MIN_STROKE:
            near_canvas = painted[yi, xi] & (np.linalg.norm(here - canvas[yi, xi], axis=-1)
                                             < np.linalg.norm(here - colour, axis=-1))
            alive &= ~near_canvas
        g = np.stack([gx[yi, xi], gy[yi, xi]], axis=-1)
        mag = np.linalg.norm(g, axis=-1)
        alive &= mag > 1e-9
        d = np.stack([-g[:, 1], g[:, 0]], axis=-1) / np.maximum(mag, 1e-9)[:, None]
        d = np.where((np.sum(d * last, axis=-1) < 0)[:, None], -d, d)
        nx, ny = x + radius * d[:, 0], y + radius * d[:, 1]
        alive &= (nx >= 0) & (nx <= w - 1) & (ny >= 0) & (ny <= h - 1)
        if not alive.any():
            break
        x, y, last = np.where(alive, nx, x), np.where(alive, ny, y), np.where(alive[:, None], d, last)
        pts[alive, i, 0], pts[alive, i, 1] = x[alive], y[alive]
        count += alive
    return pts, count, colour


def _paint(canvas, painted, pts, count, colour, radius, order):
    """Round brushes of `radius` along each stroke's polyline, later strokes in `order` over
    earlier ones."""
    h, w = canvas.shape[:2]
    r = int(np.ceil(radius))
    oy, ox = np.mgrid[-r:r + 1, -r:r + 1]
    disc = ox * ox + oy * oy <= radius * radius + 1e-9
    oy, ox = oy[disc], ox[disc]
    # Dabs along each segment, at most half a radius (and a pixel) apart.
    step = max(0.5, 0.5 * radius)
    sx, sy, sk = [], [], []
    for j in range(MAX_STROKE):
        has = count > j
        if j == 0:
            sx.append(pts[has, 0, 0]), sy.append(pts[has, 0, 1]), sk.append(np.nonzero(has)[0])
            continue
        k = np.nonzero(has)[0]
        a, b = pts[k, j - 1], pts[k, j]
        m = max(1, int(np.ceil(radius / step)))
        for f in (np.arange(1, m + 1) / m):
            q = a + (b - a) * f
            sx.append(q[:, 0]), sy.append(q[:, 1]), sk.append(k)
    dx, dy, dk = np.concatenate(sx), np.concatenate(sy), np.concatenate(sk)
    rank = np.empty(len(order), np.int64)
    rank[order] = np.arange(1, len(order) + 1)   # 1-based: 0 is unpainted
    top = np.zeros(h * w, np.int64)
    per = max(1, DAB_CHUNK // len(ox))
    cx, cy = np.rint(dx).astype(np.int64), np.rint(dy).astype(np.int64)
    for b in range(0, len(dx), per):
        px = (cx[b:b + per, None] + ox[None]).ravel()
        py = (cy[b:b + per, None] + oy[None]).ravel()
        rk = np.repeat(rank[dk[b:b + per]], len(ox))
        ok = (px >= 0) & (px < w) & (py >= 0) & (py < h)
        np.maximum.at(top, py[ok] * w + px[ok], rk[ok])
    top = top.reshape(h, w)
    hit = top > 0
    by_rank = np.empty((len(order) + 1, 3))
    by_rank[rank] = colour
    canvas[hit] = by_rank[top[hit]]
    painted |= hit


def paint(image: np.ndarray, brush: float, layers: int, seed: int, exposure: float = 0.0) -> np.ndarray:
    """The (H, W, 3) linear image painted in strokes (module docstring)."""
    scale = 2.0 ** exposure
    src = _encode(np.asarray(image, np.float64) * scale)
    h, w = src.shape[:2]
    rng = np.random.default_rng(seed)
    canvas = np.zeros_like(src)
    painted = np.zeros((h, w), bool)
    for level in range(layers):
        radius = max(brush / 2 ** level, 0.5)
        ref = blur(src, BLUR * radius)
        gx, gy = _gradient(ref @ np.array([0.2126, 0.7152, 0.0722]))
        err = np.linalg.norm(canvas - ref, axis=-1)
        y0, x0 = _starts(err, painted, max(1, int(round(radius))))
        if not len(y0):
            continue
        pts, count, colour = _strokes(ref, canvas.copy(), painted.copy(), gx, gy, y0, x0, radius)
        _paint(canvas, painted, pts, count, colour, radius, rng.permutation(len(y0)))
    canvas[~painted] = src[~painted]   # nothing left bare
    return (_decode(canvas) / scale).astype(np.float32)
