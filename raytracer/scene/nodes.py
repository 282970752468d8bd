"""Scene DAG nodes as Python sees them. The DAG itself lives in the script's Lua state
(lua/dag.lua: integer ids into arrays, filled by the gr calls at Lua speed); Python holds
only what Lua cannot: the data of meshes, parametric shapes and CSG solids (ShapeData),
materials, lights and textures. NodeRef reads one node when Python needs it (error
messages, CSG operands); scene/flatten.py reads the whole store in bulk.

Every gr transform call pre-multiplies the node's matrix (M <- T * M), so calls act in the
order written, each in the parent's frame. A moving node (n:motion) also has a matrix at
shutter close: n:motion pre-multiplies only that one, the classic calls both."""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from raytracer import _core
from raytracer.scene.transforms import compose

# Every kind of primitive and what it is (name, kind, parameter names, solid, area light):
# the core's registry (ext/shapes/registry.h). GeometryNode.shape is a name of it.
SHAPES = _core.shapes
SPHERE, BOX, MESH, CSG = "sphere", "box", "mesh", "csg"   # the kinds Python itself treats apart


def shape_params(node) -> tuple | np.ndarray:
    """A node's shape parameters as the core reads them: its kind's parameter names
    (_core.shapes[kind].params), in that order, then its kind's variable tail (a blob's
    balls, _core.shapes[kind].tail: a list of tail_fields-tuples, or a float64 array, as an
    implicit surface's million samples are), flattened."""
    info = SHAPES[node.shape]
    named = tuple(node.shape_params[name] for name in info.params)
    if not info.tail:
        return named
    tail = node.shape_params[info.tail]
    if isinstance(tail, np.ndarray):
        return np.concatenate([np.asarray(named, np.float64), tail.ravel()])
    return named + tuple(x for entry in tail for x in entry)


def param_run(runs: list[tuple[int, tuple]]) -> tuple[np.ndarray | None, np.ndarray | None]:
    """The flat float64 run of parameters the core reads (Scene.add_shapes' params with
    param_start), from runs of (count, params): each run's params stored once and its
    count shapes all starting there, so instances share them and no shape is padded.
    (None, None) when no shape has parameters."""
    if not any(len(p) for _, p in runs):
        return None, None
    chunks, flat, start, at = [], [], [], 0
    for k, p in runs:
        start.append(np.full(k, at, np.int64))
        if isinstance(p, np.ndarray):   # a long tail: kept as an array
            chunks += [np.array(flat, np.float64), p]
            flat = []
        else:
            flat.extend(p)
        at += len(p)
    chunks.append(np.array(flat, np.float64))
    return np.concatenate(chunks), np.concatenate(start)


def param_rows(runs: list[tuple[int, tuple]], min_width: int = 0) -> np.ndarray | None:
    """The (N, P) float64 parameter table the core reads, from runs of (count, params):
    each run's params repeated count times, P the widest (at least min_width), zeros
    after a shorter run's params. None when P would be 0."""
    width = max([min_width, *(len(p) for _, p in runs)])
    if width == 0:
        return None
    rows = np.zeros((sum(k for k, _ in runs), width))
    at = 0
    for k, p in runs:
        rows[at:at + k, :len(p)] = p
        at += k
    return rows


@dataclass(eq=False)
class Where:
    """Where a scene call was made: display path and 1-based line."""

    path: str
    line: int
    via_tail_call: bool = False  # the gr call was `return gr.f(...)`; line is the caller's


@dataclass(eq=False)
class ShapeData:
    """What a mesh, parametric shape or CSG node carries beyond its matrix: its kind's
    parameters by name (SHAPES[shape].params), the core mesh, or the CSG operation and its
    two operands."""

    shape: str
    shape_params: dict = field(default_factory=dict)
    mesh: Any = None          # raytracer._core.Mesh for meshes
    mesh_path: str = ""
    op: str = ""              # union | intersection | difference
    operands: tuple = ()      # (NodeRef, NodeRef)


class NodeRef:
    """One node of the Lua DAG. `dag` answers: info(id) -> (kind code, name, where,
    material id, aux, matrix block, close block, surfaced), matrix(block) -> 12 numbers,
    place(aux) -> (x, y, z, size), children(id) -> [(id, where)], object(id), surface(id)
    -> (texture, bump, strength), medium(id) -> Medium or None, node(id) -> NodeRef."""

    __slots__ = ("dag", "id", "_info")

    def __init__(self, dag, node_id: int):
        self.dag, self.id, self._info = dag, node_id, None

    def _get(self, k: int):
        if self._info is None:
            self._info = self.dag.info(self.id)
        return self._info[k]

    kind = property(lambda self: self._get(0))
    name = property(lambda self: self._get(1))
    where = property(lambda self: self._get(2))

    @property
    def is_geometry(self) -> bool:
        return self.kind >= KIND_CODES[MESH]

    @property
    def shape(self) -> str | None:
        return CODE_KINDS.get(self.kind) if self.is_geometry else None

    @property
    def data(self) -> ShapeData | None:
        """Mesh, parametric shape and CSG data (None for the shapes Lua places itself)."""
        return self.dag.object(self._get(4)) if self.shape in PYTHON_SHAPES else None

    @property
    def material(self):
        m = self._get(3)
        return None if m < 0 else self.dag.object(m)

    @property
    def matrix(self) -> np.ndarray:
        return _square(self.dag.matrix(self._get(5)))

    @property
    def matrix_close(self) -> np.ndarray | None:
        b = self._get(6)
        return None if b == 0 else _square(self.dag.matrix(b))

    @property
    def shape_matrix(self) -> np.ndarray:
        """Object-space placement of the canonical shape (an nh primitive's centre and
        size), applied after the node's own matrix: world = parent * M * shape_matrix."""
        if self.shape in PYTHON_SHAPES or self._get(4) == 0:
            return np.eye(4)
        x, y, z, s = self.dag.place(self._get(4))
        return placement(x, y, z, s)

    @property
    def children(self) -> list:
        return [(self.dag.node(c), w) for c, w in self.dag.children(self.id)]

    @property
    def shape_params(self) -> dict:
        d = self.data
        return d.shape_params if d is not None else {}

    def local_for_children(self) -> np.ndarray:
        """The matrix this node's children see (a joint adds its pose)."""
        pose = self._get(8)
        return self.matrix if pose == 0 else compose(_square(self.dag.matrix(pose)), self.matrix)

    mesh = property(lambda self: self.data.mesh)
    operands = property(lambda self: self.data.operands)
    op = property(lambda self: self.data.op)

    def _surface(self, k: int):
        return self.dag.surface(self.id)[k] if self._get(7) else (None, None, 1.0)[k]

    texture = property(lambda self: self._surface(0))
    bump = property(lambda self: self._surface(1))
    bump_strength = property(lambda self: self._surface(2))
    medium = property(lambda self: self.dag.medium(self.id) if self._get(7) else None)   # n:set_medium


def _square(m12) -> np.ndarray:
    m = np.eye(4)
    m[:3] = np.array(m12, dtype=np.float64).reshape(3, 4)
    return m


def placement(x: float, y: float, z: float, s: float) -> np.ndarray:
    """An nh primitive's object matrix: scale by s, then move to (x, y, z)."""
    m = np.eye(4)
    m[0, 0] = m[1, 1] = m[2, 2] = s
    m[:3, 3] = (x, y, z)
    return m


# The kind codes of the Lua store (lua/dag.lua): the core's ShapeKind for geometry, and
# two below them for plain nodes and joints.
KIND_CODES = {**{k: int(v) for k, v in _core.ShapeKind.__members__.items()}, "node": -3, "joint": -2}
CODE_KINDS = {v: k for k, v in KIND_CODES.items()}
PYTHON_SHAPES = frozenset({MESH, CSG, "torus", "quadric", "blob", "implicit", "bezier", "volume"})   # their data is a ShapeData
