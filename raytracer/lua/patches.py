"""The gr calls of Bezier patches (gr-api.md section 4, "Implicit surfaces, patches,
subdivision"): gr.bezier_patch and gr.patches, a mixin of GrBindings (lua/gr.py). Both make
one geometry node whose primitive holds its patches (ext/shapes/bezier.h); here each patch's
box and its subpatches' boxes are found by de Casteljau subdivision, for the core's search."""

from __future__ import annotations

import numpy as np

from raytracer import _core
from raytracer.errors import SceneError
from raytracer.lua.values import Args, describe, is_table
from raytracer.scene.assets import not_found
from raytracer.scene.nodes import ShapeData, Where

PATCH_CALLS = ["bezier_patch", "patches"]
SPLIT = 4                              # subpatches a side: kBezierSplit in ext/shapes/bezier.h
MAX_PATCHES = 100_000


def _split(c: np.ndarray, t: float) -> tuple[np.ndarray, np.ndarray]:
    """De Casteljau: the control points (..., 4, 3) of the cubic's two halves at t."""
    a = c[..., :3, :] * (1 - t) + c[..., 1:, :] * t
    b = a[..., :2, :] * (1 - t) + a[..., 1:, :] * t
    m = b[..., :1, :] * (1 - t) + b[..., 1:, :] * t
    left = np.concatenate([c[..., :1, :], a[..., :1, :], b[..., :1, :], m], axis=-2)
    right = np.concatenate([m, b[..., 1:, :], a[..., 2:, :], c[..., 3:, :]], axis=-2)
    return left, right


def _pieces(c: np.ndarray, n: int) -> list[np.ndarray]:
    """The cubic (..., 4, 3) cut into n equal pieces along its parameter."""
    out, rest = [], c
    for k in range(n, 1, -1):
        piece, rest = _split(rest, 1.0 / k)
        out.append(piece)
    return out + [rest]


def patch_entry(points: np.ndarray) -> np.ndarray:
    """The core's numbers for one patch (ext/shapes/bezier.h): its 16 control points
    (rows P[v][u]), its box, and its SPLIT^2 subpatches' boxes (u fastest)."""
    grid = points.reshape(4, 4, 3)                  # [v][u]
    boxes = []
    rows = _pieces(np.swapaxes(grid, 0, 1), SPLIT)  # cut along v: each [u][v-piece]
    by_v = [np.swapaxes(r, 0, 1) for r in rows]     # [v][u] for each v-piece
    for piece in by_v:
        for sub in _pieces(piece, SPLIT):           # cut along u
            boxes += [*sub.reshape(-1, 3).min(0), *sub.reshape(-1, 3).max(0)]
    pts = grid.reshape(-1, 3)
    return np.concatenate([pts.ravel(), pts.min(0), pts.max(0), boxes])


class PatchCalls:
    def gr_bezier_patch(self, w: Where, name=None, points=None, *extra):
        """gr.bezier_patch(name, points): one bicubic patch, its 16 control points in row order."""
        a = Args(w, "gr.bezier_patch")
        nm = a.string(name, "argument 1 (name)")
        what = "argument 2 (points: 16 {x, y, z} in row order)"
        if not is_table(points) or sorted(points.keys()) != list(range(1, 17)):
            raise a.fail(f"{what}: a list of 16 points expected, got {describe(points)}")
        pts = np.array([a.tuple(points[i], 3, f"points[{i}]") for i in range(1, 17)])
        return nm, self._patches(nm, [pts])

    def gr_patches(self, w: Where, name=None, source=None, *extra):
        """gr.patches(name, file_or_table): patches in the classic Newell teapot format (a
        count, each patch as 16 1-based vertex indices, then the vertex count and vertices),
        from a file, or a table {patches = {{i1, ..., i16}, ...}, vertices = {{x, y, z}, ...}}."""
        a = Args(w, "gr.patches")
        nm = a.string(name, "argument 1 (name)")
        if isinstance(source, str):
            path, looked = self.rt.assets.find(source, [self.rt.dir_of(w), self.rt.scene_dir], self.rt.reads,
                                               "gr.patches", w)   # only where it may read (raytracer/access.py)
            if path is None:
                raise a.fail(not_found("patch file", source, looked))
            patches, vertices = read_newell(path, w)
        elif is_table(source):
            f = a.fields(source, {"patches": None, "vertices": None}, "argument 2 (table)")
            if "patches" not in f or "vertices" not in f:
                raise a.fail("argument 2 (table): {patches = {{16 indices}, ...}, vertices = {{x, y, z}, ...}} expected")
            vertices = [a.tuple(v, 3, f"vertices[{i}]") for i, v in _items(a, f["vertices"], "vertices")]
            patches = [[int(x) for x in a.tuple(p, 16, f"patches[{i}]")] for i, p in _items(a, f["patches"], "patches")]
        else:
            raise a.fail(f"argument 2: a patch file name or a table expected, got {describe(source)}")
        v = np.asarray(vertices, np.float64).reshape(-1, 3)
        for i, p in enumerate(patches, 1):
            bad = [x for x in p if not 1 <= x <= len(v)]
            if bad:
                raise a.fail(f"patch {i}: vertex index {bad[0]} out of range (1 to {len(v)}, 1-based)")
        if not patches:
            raise a.fail("no patches given")
        return nm, self._patches(nm, [v[np.asarray(p) - 1] for p in patches])

    def _patches(self, name: str, patches: list[np.ndarray]) -> int:
        if len(patches) > MAX_PATCHES:
            raise SceneError(f"gr.patches '{name}': more than {MAX_PATCHES:,} patches", None)
        entries = np.stack([patch_entry(p) for p in patches])
        assert entries.shape[1] == _core.shapes["bezier"].tail_fields
        return self._new(ShapeData("bezier", shape_params={"count": len(patches), "patches": entries.ravel()}))


def _items(a: Args, v, what: str):
    if not is_table(v) or not len(v):
        raise a.fail(f"argument 2 (table): {what}: a non-empty list expected, got {describe(v)}")
    return [(i, v[i]) for i in range(1, len(v) + 1)]


def read_newell(path, w: Where) -> tuple[list[list[int]], list[tuple[float, float, float]]]:
    """The Newell teapot format: the patch count, a line of 16 comma-separated 1-based
    indices a patch, the vertex count, a line of x, y, z a vertex (commas or spaces
    between numbers; blank lines and lines starting with '#' skipped)."""
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as e:
        raise SceneError(f"gr.patches: cannot read '{path}': {e}", w.path, w.line) from None
    lines = [(k, ln.replace(",", " ").split()) for k, ln in enumerate(text.splitlines(), 1)
             if ln.strip() and not ln.lstrip().startswith("#")]   # '#' lines are comments

    def fail(k: int, message: str) -> SceneError:
        return SceneError(f"{message} (patch file loaded by gr.patches at {w.path}:{w.line})", str(path), k)

    def numbers(k: int, fields: list[str], count: int, kind):
        if len(fields) != count:
            raise fail(k, f"{count} numbers expected, got {len(fields)}")
        try:
            return [kind(x) for x in fields]
        except ValueError:
            bad = next(x for x in fields if not _is(kind, x))
            raise fail(k, f"a number expected, got '{bad[:16]}'") from None

    if not lines:
        raise fail(1, "an empty patch file")
    at = 0
    n = numbers(lines[at][0], lines[at][1], 1, int)[0]
    if not 0 < n <= MAX_PATCHES or len(lines) < 1 + n + 1:
        raise fail(lines[at][0], f"a patch count from 1 to {MAX_PATCHES:,} with that many patch lines expected")
    patches = [numbers(k, f, 16, int) for k, f in lines[1:1 + n]]
    at = 1 + n
    m = numbers(lines[at][0], lines[at][1], 1, int)[0]
    if m <= 0 or len(lines) < at + 1 + m:
        raise fail(lines[at][0], f"{m} vertices announced, {len(lines) - at - 1} given")
    vertices = [tuple(numbers(k, f, 3, float)) for k, f in lines[at + 1:at + 1 + m]]
    return patches, vertices


def _is(kind, text: str) -> bool:
    try:
        kind(text)
        return True
    except ValueError:
        return False
