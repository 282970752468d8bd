"""Keyframe curves (gr-api.md, "Keyframe animation"): what n:keyframes and gr.camera_path
evaluate. Pure Python floats in a fixed order, so a curve gives the same bits everywhere.

A curve has up to three channels, each over the keys that set it:
- position: linear, Catmull-Rom or Kochanek-Bartels (a cubic Hermite segment between keys,
  tangents from the neighbouring keys, scaled for unequal key spacing as Kochanek and Bartels
  do; the ends take a mirrored phantom key, so two keys give a straight line);
  optionally at constant speed along the curve (arc-length parameterised);
- orientation: unit quaternions, slerp between keys (linear) or squad (the smooth modes);
- scale: linear between keys.
Before the first key a channel holds its first value, after the last its last. `ease`
slows each segment's start and end (the parameter goes through (1 - cos(pi s)) / 2); with
constant speed it slows the whole path's start and end instead."""
from __future__ import annotations

import math
from bisect import bisect_right
from dataclasses import dataclass, field

INTERPOLATIONS = ("linear", "catmull-rom", "kochanek-bartels")

# Gauss-Legendre nodes and weights on [0, 1] (5 points: exact for polynomials of degree 9).
_GL = [(0.5 - 0.453089922969332, 0.118463442528095), (0.5 - 0.269234655052841, 0.239314335249683),
       (0.5, 0.284444444444444), (0.5 + 0.269234655052841, 0.239314335249683),
       (0.5 + 0.453089922969332, 0.118463442528095)]
_SUBSTEPS = 16   # arc-length table entries per segment


def _ease(s: float) -> float:
    return 0.5 - 0.5 * math.cos(math.pi * s)


def _lerp(a, b, s: float) -> tuple:
    return tuple(x + (y - x) * s for x, y in zip(a, b))


# -- quaternions (w, x, y, z) ------------------------------------------------------------
def qnormalise(q) -> tuple:
    n = math.sqrt(sum(x * x for x in q))
    return tuple(x / n for x in q)


def qmul(a, b) -> tuple:
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return (aw * bw - ax * bx - ay * by - az * bz, aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx, aw * bz + ax * by - ay * bx + az * bw)


def qconj(q) -> tuple:
    return (q[0], -q[1], -q[2], -q[3])


def qdot(a, b) -> float:
    return sum(x * y for x, y in zip(a, b))


def axis_angle(axis, degrees: float) -> tuple:
    """The unit quaternion turning `degrees` about `axis` (right-handed)."""
    n = math.sqrt(sum(x * x for x in axis))
    h = math.radians(degrees) / 2
    s = math.sin(h) / n
    return (math.cos(h), axis[0] * s, axis[1] * s, axis[2] * s)


def slerp(a, b, s: float) -> tuple:
    """Constant angular speed from unit a to unit b (b in a's hemisphere: the short way)."""
    c = min(1.0, max(-1.0, qdot(a, b)))
    if c > 0.9999995:
        return qnormalise(_lerp(a, b, s))
    half = math.acos(c)
    w0, w1 = math.sin((1 - s) * half) / math.sin(half), math.sin(s * half) / math.sin(half)
    return tuple(w0 * x + w1 * y for x, y in zip(a, b))


def qlog(q) -> tuple:
    """log of a unit quaternion: (0, theta/2 * axis)."""
    v = math.sqrt(q[1] * q[1] + q[2] * q[2] + q[3] * q[3])
    if v < 1e-12:
        return (0.0, 0.0, 0.0, 0.0)
    k = math.atan2(v, q[0]) / v
    return (0.0, q[1] * k, q[2] * k, q[3] * k)


def qexp(q) -> tuple:
    v = math.sqrt(q[1] * q[1] + q[2] * q[2] + q[3] * q[3])
    if v < 1e-12:
        return (1.0, 0.0, 0.0, 0.0)
    k = math.sin(v) / v
    return (math.cos(v), q[1] * k, q[2] * k, q[3] * k)


def rotation_matrix(q) -> list[list[float]]:
    w, x, y, z = qnormalise(q)
    return [[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]]


# -- channels ------------------------------------------------------------------------------
@dataclass(frozen=True)
class Style:
    interpolation: str = "catmull-rom"
    tension: float = 0.0
    continuity: float = 0.0
    bias: float = 0.0
    ease: bool = False
    constant_speed: bool = False


def _segment(times: tuple, t: float) -> tuple[int, float]:
    """(i, s): t lies s of the way from key i to key i + 1 (clamped to the ends)."""
    if t <= times[0] or len(times) == 1:
        return 0, 0.0
    if t >= times[-1]:
        return len(times) - 2, 1.0
    i = bisect_right(times, t) - 1
    return i, (t - times[i]) / (times[i + 1] - times[i])


@dataclass
class PositionChannel:
    times: tuple
    points: tuple          # 3-tuples
    style: Style
    _tangents: list = field(default_factory=list)   # (incoming, outgoing) a key, per unit s
    _lengths: list = field(default_factory=list)    # cumulative arc length at each substep

    def __post_init__(self):
        p, t, st = self.points, self.times, self.style
        n = len(p)
        if st.interpolation == "linear" or n < 2:
            return
        tn, c, b = (st.tension, st.continuity, st.bias) if st.interpolation == "kochanek-bartels" else (0, 0, 0)
        for i in range(n):
            prev = p[i - 1] if i > 0 else _lerp(p[1], p[0], 2.0)          # phantom 2 P0 - P1
            nxt = p[i + 1] if i < n - 1 else _lerp(p[-2], p[-1], 2.0)     # phantom 2 Pn - Pn-1
            d0 = t[i] - t[i - 1] if i > 0 else t[1] - t[0]
            d1 = t[i + 1] - t[i] if i < n - 1 else t[-1] - t[-2]
            back = tuple(a - z for a, z in zip(p[i], prev))
            fwd = tuple(z - a for a, z in zip(p[i], nxt))
            ka, kb = (1 - tn) * (1 + c) * (1 + b) / 2, (1 - tn) * (1 - c) * (1 - b) / 2   # incoming
            kc, kd = (1 - tn) * (1 - c) * (1 + b) / 2, (1 - tn) * (1 + c) * (1 - b) / 2   # outgoing
            incoming = tuple((ka * u + kb * v) * 2 * d0 / (d0 + d1) for u, v in zip(back, fwd))
            outgoing = tuple((kc * u + kd * v) * 2 * d1 / (d0 + d1) for u, v in zip(back, fwd))
            self._tangents.append((incoming, outgoing))
        if st.constant_speed:
            total = 0.0
            for i in range(n - 1):
                row = [total]
                for k in range(_SUBSTEPS):
                    total += self._length(i, k / _SUBSTEPS, (k + 1) / _SUBSTEPS)
                    row.append(total)
                self._lengths.append(row)

    def at_segment(self, i: int, s: float) -> tuple:
        p = self.points
        if len(p) == 1:
            return p[0]
        if not self._tangents:
            return _lerp(p[i], p[i + 1], s)
        h00, h10 = 2 * s ** 3 - 3 * s * s + 1, s ** 3 - 2 * s * s + s
        h01, h11 = -2 * s ** 3 + 3 * s * s, s ** 3 - s * s
        m0, m1 = self._tangents[i][1], self._tangents[i + 1][0]
        return tuple(h00 * a + h10 * u + h01 * z + h11 * v for a, u, z, v in zip(p[i], m0, p[i + 1], m1))

    def _speed(self, i: int, s: float) -> float:
        """|dP/ds| on segment i."""
        p = self.points
        if not self._tangents:
            d = [z - a for a, z in zip(p[i], p[i + 1])]
        else:
            g00, g10, g01, g11 = 6 * s * s - 6 * s, 3 * s * s - 4 * s + 1, -6 * s * s + 6 * s, 3 * s * s - 2 * s
            m0, m1 = self._tangents[i][1], self._tangents[i + 1][0]
            d = [g00 * a + g10 * u + g01 * z + g11 * v for a, u, z, v in zip(p[i], m0, p[i + 1], m1)]
        return math.sqrt(sum(x * x for x in d))

    def _length(self, i: int, s0: float, s1: float) -> float:
        return (s1 - s0) * sum(w * self._speed(i, s0 + (s1 - s0) * x) for x, w in _GL)

    def length(self) -> float:
        """The whole curve's arc length (Gauss-Legendre on 16 pieces a segment)."""
        if len(self.points) < 2:
            return 0.0
        if self._lengths:
            return self._lengths[-1][-1]
        return sum(self._length(i, k / _SUBSTEPS, (k + 1) / _SUBSTEPS)
                   for i in range(len(self.points) - 1) for k in range(_SUBSTEPS))

    def at(self, t: float) -> tuple:
        if len(self.points) == 1:
            return self.points[0]
        st = self.style
        if not st.constant_speed:
            i, s = _segment(self.times, t)
            return self.at_segment(i, _ease(s) if st.ease else s)
        f = min(1.0, max(0.0, (t - self.times[0]) / (self.times[-1] - self.times[0])))
        return self.at_segment(*self._at_length((_ease(f) if st.ease else f) * self.length()))

    def _at_length(self, target: float) -> tuple[int, float]:
        """(segment, s) where the arc length from the first key is `target`."""
        if not self._lengths:   # linear: each segment's length is exact
            lens = [self._length(i, 0.0, 1.0) for i in range(len(self.points) - 1)]
            acc = 0.0
            for i, seg in enumerate(lens):
                if target <= acc + seg or i == len(lens) - 1:
                    return i, (min(1.0, (target - acc) / seg) if seg > 0 else 0.0)
                acc += seg
        flat = [(i, k) for i in range(len(self._lengths)) for k in range(_SUBSTEPS)]
        for i, k in flat:
            row = self._lengths[i]
            if target <= row[k + 1] or (i, k) == flat[-1]:
                break
        lo, hi, base = k / _SUBSTEPS, (k + 1) / _SUBSTEPS, row[k]
        a, b = lo, hi
        for _ in range(48):   # bisection: the length up to s grows with s
            m = 0.5 * (a + b)
            if base + self._length(i, lo, m) < target:
                a = m
            else:
                b = m
        return i, 0.5 * (a + b)


@dataclass
class RotationChannel:
    times: tuple
    quats: tuple           # unit, each in the previous one's hemisphere
    style: Style
    _controls: list = field(default_factory=list)   # squad's inner quaternions

    def __post_init__(self):
        q = [qnormalise(self.quats[0])]
        for x in self.quats[1:]:
            x = qnormalise(x)
            q.append(x if qdot(q[-1], x) >= 0 else tuple(-v for v in x))
        self.quats = tuple(q)
        if self.style.interpolation == "linear" or len(q) < 3:
            return
        for i in range(len(q)):
            if i == 0 or i == len(q) - 1:
                self._controls.append(q[i])
                continue
            inv = qconj(q[i])
            a, b = qlog(qmul(inv, q[i + 1])), qlog(qmul(inv, q[i - 1]))
            self._controls.append(qmul(q[i], qexp(tuple(-(x + y) / 4 for x, y in zip(a, b)))))

    def at(self, t: float) -> tuple:
        q = self.quats
        if len(q) == 1:
            return q[0]
        i, s = _segment(self.times, t)
        if self.style.ease:
            s = _ease(s)
        if not self._controls:
            return slerp(q[i], q[i + 1], s)
        c0, c1 = self._controls[i], self._controls[i + 1]
        inner = slerp(c0, c1 if qdot(c0, c1) >= 0 else tuple(-v for v in c1), s)
        outer = slerp(q[i], q[i + 1], s)
        return qnormalise(slerp(outer, inner if qdot(outer, inner) >= 0 else tuple(-v for v in inner),
                                2 * s * (1 - s)))


@dataclass
class LinearChannel:
    times: tuple
    values: tuple
    style: Style

    def at(self, t: float) -> tuple:
        if len(self.values) == 1:
            return self.values[0]
        i, s = _segment(self.times, t)
        return _lerp(self.values[i], self.values[i + 1], _ease(s) if self.style.ease else s)


@dataclass
class Keyframes:
    """n:keyframes: T(t) R(t) S(t) (scale, then the rotation, then the translation)."""
    translate: PositionChannel | None
    rotate: RotationChannel | None
    scale: LinearChannel | None

    def parts(self, t: float) -> tuple:
        return (self.translate.at(t) if self.translate else (0.0, 0.0, 0.0),
                self.rotate.at(t) if self.rotate else (1.0, 0.0, 0.0, 0.0),
                self.scale.at(t) if self.scale else (1.0, 1.0, 1.0))

    def matrix(self, t: float) -> tuple:
        """The 12 numbers (3x4, row-major) of the transform at time t."""
        p, q, sc = self.parts(t)
        r = rotation_matrix(q)
        return tuple(v for i in range(3) for v in (r[i][0] * sc[0], r[i][1] * sc[1], r[i][2] * sc[2], p[i]))


@dataclass
class CameraPath:
    """gr.camera_path: the eye along a position curve, the view and up from a rotation
    curve through each key's camera frame (so they stay at right angles)."""
    eye: PositionChannel
    frame: RotationChannel

    def at(self, t: float) -> tuple[tuple, tuple, tuple]:
        r = rotation_matrix(self.frame.at(t))
        view = tuple(-r[i][2] for i in range(3))
        up = tuple(r[i][1] for i in range(3))
        return self.eye.at(t), view, up


def camera_frame(view, up) -> tuple:
    """The quaternion of the camera frame (x right, y up, z backwards: -view)."""
    def norm(v):
        n = math.sqrt(sum(x * x for x in v))
        return tuple(x / n for x in v)

    def cross(a, b):
        return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])

    z = norm(tuple(-x for x in view))
    x = norm(cross(up, z))
    y = cross(z, x)
    m = [[x[0], y[0], z[0]], [x[1], y[1], z[1]], [x[2], y[2], z[2]]]
    return quaternion_of(m)


def quaternion_of(r) -> tuple:
    """Shepperd's method (as ext/motion/motion.cpp)."""
    tr = r[0][0] + r[1][1] + r[2][2]
    if tr > 0:
        s = 2 * math.sqrt(tr + 1)
        q = (s / 4, (r[2][1] - r[1][2]) / s, (r[0][2] - r[2][0]) / s, (r[1][0] - r[0][1]) / s)
    elif r[0][0] > r[1][1] and r[0][0] > r[2][2]:
        s = 2 * math.sqrt(1 + r[0][0] - r[1][1] - r[2][2])
        q = ((r[2][1] - r[1][2]) / s, s / 4, (r[0][1] + r[1][0]) / s, (r[0][2] + r[2][0]) / s)
    elif r[1][1] > r[2][2]:
        s = 2 * math.sqrt(1 + r[1][1] - r[0][0] - r[2][2])
        q = ((r[0][2] - r[2][0]) / s, (r[0][1] + r[1][0]) / s, s / 4, (r[1][2] + r[2][1]) / s)
    else:
        s = 2 * math.sqrt(1 + r[2][2] - r[0][0] - r[1][1])
        q = ((r[1][0] - r[0][1]) / s, (r[0][2] + r[2][0]) / s, (r[1][2] + r[2][1]) / s, s / 4)
    return qnormalise(q)
