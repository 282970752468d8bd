"""Writes the small OBJ meshes the bundled scenes use. Run from anywhere:

    python3 scenes/meshes/make_meshes.py

Each file exercises a different part of the OBJ reader:
  ico.obj    icosahedron, plain `f a b c` triangles, no normals (flat-shaded)
  gem.obj    a cut jewel: an octagonal table face and quads (n-gons, fan-triangulated)
  torus.obj  a smooth torus: `vn` normals, quad faces in the `f a//n` form
  vase.obj   a lathed vase: `v`/`vt`/`vn` ring by ring, faces `f a/t/n` with negative indices
  ring.obj   a square ring of 16 quads, a Catmull-Clark control cage (scenes/subdivision.lua)
  sheet.obj  an open, wavy 4 x 4 grid of quads: a subdivision surface with a boundary
"""
from __future__ import annotations

import math
from pathlib import Path

HERE = Path(__file__).resolve().parent


def fmt(*xs: float) -> str:
    """Numbers to six decimals without trailing zeros (and no '-0')."""
    return " ".join(f"{round(x, 6) + 0.0:.6f}".rstrip("0").rstrip(".") for x in xs)


def write(name: str, lines: list[str]) -> None:
    (HERE / name).write_text("\n".join(lines) + "\n")


def icosahedron() -> list[str]:
    """Circumradius 1, centred on the origin."""
    t = (1 + math.sqrt(5)) / 2
    s = 1 / math.sqrt(1 + t * t)
    verts = [(-1, t, 0), (1, t, 0), (-1, -t, 0), (1, -t, 0),
             (0, -1, t), (0, 1, t), (0, -1, -t), (0, 1, -t),
             (t, 0, -1), (t, 0, 1), (-t, 0, -1), (-t, 0, 1)]
    faces = [(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11),
             (1, 5, 9), (5, 11, 4), (11, 10, 2), (10, 7, 6), (7, 1, 8),
             (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8), (3, 8, 9),
             (4, 9, 5), (2, 4, 11), (6, 2, 10), (8, 6, 7), (9, 8, 1)]
    out = ["# icosahedron, circumradius 1, flat faces (no vn)", "o icosahedron", "s off"]
    out += [f"v {fmt(x * s, y * s, z * s)}" for x, y, z in verts]
    out += [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in faces]
    return out


def gem(sides: int = 8) -> list[str]:
    """A brilliant-ish cut: table (one n-gon) at y = 0.6, crown quads down to the girdle
    (radius 1 at y = 0.25), pavilion triangles down to the culet at y = -0.9."""
    out = ["# a cut gem: one octagonal table face, quad crown facets, triangular pavilion",
           "mtllib gem.mtl", "o gem", "g crown", "usemtl stone"]
    table = [(0.55 * math.cos(2 * math.pi * (i + 0.5) / sides), 0.6,
              0.55 * math.sin(2 * math.pi * (i + 0.5) / sides)) for i in range(sides)]
    girdle = [(math.cos(2 * math.pi * (i + 0.5) / sides), 0.25,
               math.sin(2 * math.pi * (i + 0.5) / sides)) for i in range(sides)]
    verts = table + girdle + [(0.0, -0.9, 0.0)]
    out += [f"v {fmt(*v)}" for v in verts]
    T = lambda i: 1 + i % sides                 # noqa: E731  1-based indices
    G = lambda i: 1 + sides + i % sides         # noqa: E731
    culet = 2 * sides + 1
    # Counter-clockwise seen from outside. Table normal +y: seen from above, angle
    # decreasing is counter-clockwise in the xz-plane viewed from +y.
    out.append("f " + " ".join(str(T(i)) for i in reversed(range(sides))))
    for i in range(sides):
        out.append(f"f {T(i)} {T(i + 1)} {G(i + 1)} {G(i)}")
    out += ["g pavilion", "s 1"]
    for i in range(sides):
        out.append(f"f {G(i)} {G(i + 1)} {culet}")
    return out


def torus(major: int = 32, minor: int = 16, r: float = 0.35) -> list[str]:
    """Major radius 1 in the xz-plane, tube radius r; smooth normals."""
    out = [f"# torus: major radius 1, tube radius {r}, {major}x{minor} quads, smooth vn", "o torus"]
    for i in range(major):
        u = 2 * math.pi * i / major
        for j in range(minor):
            v = 2 * math.pi * j / minor
            out.append(f"v {fmt((1 + r * math.cos(v)) * math.cos(u), r * math.sin(v), (1 + r * math.cos(v)) * math.sin(u))}")
    for i in range(major):
        u = 2 * math.pi * i / major
        for j in range(minor):
            v = 2 * math.pi * j / minor
            out.append(f"vn {fmt(math.cos(v) * math.cos(u), math.sin(v), math.cos(v) * math.sin(u))}")
    idx = lambda i, j: 1 + (i % major) * minor + (j % minor)  # noqa: E731
    for i in range(major):
        for j in range(minor):
            q = [idx(i, j), idx(i, j + 1), idx(i + 1, j + 1), idx(i + 1, j)]
            out.append("f " + " ".join(f"{k}//{k}" for k in q))
    return out


def vase(segments: int = 28) -> list[str]:
    """A surface of revolution about y, from y = 0 (closed foot) to y = 2 (open lip).
    Written ring by ring; each band of faces refers back to the two rings just written
    with negative (relative) indices, the way streaming OBJ exporters do."""
    profile = []  # (radius, y) from the bottom up
    rings = 24
    for k in range(rings + 1):
        y = 2.0 * k / rings
        body = 0.5 * math.exp(-((y - 0.65) / 0.5) ** 2)      # the belly
        lip = 0.22 * max(0.0, (y - 1.55) / 0.45) ** 2       # the flared lip
        profile.append((0.28 + body + lip, y))
    # Normals of the profile curve (radius r(y)): outward (dy, -dr) normalised, in (r, y).
    normals = []
    for k in range(len(profile)):
        a = profile[max(k - 1, 0)]
        b = profile[min(k + 1, len(profile) - 1)]
        dr, dy = b[0] - a[0], b[1] - a[1]
        ln = math.hypot(dr, dy)
        normals.append((dy / ln, -dr / ln))
    n = segments
    out = [f"# vase: a lathed profile, {n} segments, v/vt/vn written ring by ring,",
           "# faces 'f v/t/n' with negative (relative) indices", "o vase"]
    # The foot: a centre vertex, then the bottom ring, then triangles.
    out += ["v 0 0 0", "vt 0.5 0", "vn 0 -1 0"]
    for k, ((radius, y), (nr, ny)) in enumerate(zip(profile, normals)):
        for i in range(n + 1):  # the seam vertex is repeated so vt can wrap to 1
            a = 2 * math.pi * i / n
            out.append(f"v {fmt(radius * math.cos(a), y, -radius * math.sin(a))}")
            out.append(f"vt {fmt(i / n, y / 2)}")
            out.append(f"vn {fmt(nr * math.cos(a), ny, -nr * math.sin(a))}")
        m = n + 1
        if k == 0:
            # Foot: fan from the centre (index -(m+1)) to ring 0; flat normal down.
            c = -(m + 1)
            for i in range(n):
                out.append(f"f {c}/{c}/{c} {i - m + 1}/{i - m + 1}/{c} {i - m}/{i - m}/{c}")
        else:
            # Quads between the previous ring (-2m .. -m-1) and this one (-m .. -1).
            for i in range(n):
                p0, p1 = i - 2 * m, i + 1 - 2 * m
                c0, c1 = i - m, i + 1 - m
                out.append(f"f {p0}/{p0}/{p0} {p1}/{p1}/{p1} {c1}/{c1}/{c1} {c0}/{c0}/{c0}")
    return out


def ring() -> list[str]:
    """A square ring (a square section swept round a square, 4 x 4 quads): outer half-width
    1, inner 0.5, height 0.5, centred on the origin, faces counter-clockwise seen from outside."""
    lines = ["# a square ring: a Catmull-Clark control cage (16 quads)"]
    corners = [(1, 1), (-1, 1), (-1, -1), (1, -1)]
    section = [(1.0, -0.25), (1.0, 0.25), (0.5, 0.25), (0.5, -0.25)]   # (scale of the corner, height)
    for cx, cz in corners:
        for s, y in section:
            lines.append("v " + fmt(cx * s, y, cz * s))
    for i in range(4):
        for j in range(4):
            a, b = 4 * i + j + 1, 4 * i + (j + 1) % 4 + 1
            c, d = 4 * ((i + 1) % 4) + (j + 1) % 4 + 1, 4 * ((i + 1) % 4) + j + 1
            lines.append(f"f {a} {d} {c} {b}")
    return lines


def sheet(n: int = 4) -> list[str]:
    """An open n x n grid of unit quads over [-n/2, n/2]^2 in the xz plane, its heights a
    wave, faces counter-clockwise seen from above (+y)."""
    lines = ["# an open wavy sheet of quads: a subdivision surface with a boundary"]
    for j in range(n + 1):
        for i in range(n + 1):
            x, z = i - n / 2, j - n / 2
            lines.append("v " + fmt(x, 0.6 * math.sin(1.7 * x) * math.cos(1.1 * z), z))
    at = lambda i, j: j * (n + 1) + i + 1   # noqa: E731
    for j in range(n):
        for i in range(n):
            lines.append(f"f {at(i, j)} {at(i, j + 1)} {at(i + 1, j + 1)} {at(i + 1, j)}")
    return lines


def main() -> None:
    write("ico.obj", icosahedron())
    write("gem.obj", gem())
    write("torus.obj", torus())
    write("vase.obj", vase())
    write("ring.obj", ring())
    write("sheet.obj", sheet())


if __name__ == "__main__":
    main()
