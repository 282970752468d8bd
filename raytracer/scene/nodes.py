"""Scene DAG nodes. Every gr transform call pre-multiplies the node's matrix
(M <- T * M), so calls act in the order written, each in the parent's frame.

A moving node (n:motion) also has a matrix at shutter close, `matrix_close`: n:motion
pre-multiplies only that one, the classic calls both, so the motion is one more step in the
sequence of calls, the one that happens over the shutter."""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from raytracer import _core
from raytracer.scene.materials import Material

# Every kind of primitive and what it is (name, kind, parameter names, solid, area light):
# the core's registry (ext/shapes/registry.h). GeometryNode.shape is a name of it.
SHAPES = _core.shapes
SPHERE, BOX, MESH, CSG = "sphere", "box", "mesh", "csg"   # the kinds Python itself treats apart


def shape_params(node) -> tuple:
    """A node's shape parameters as the core reads them: its kind's parameter names
    (_core.shapes[kind].params), in that order, then its kind's variable tail (a blob's
    balls, _core.shapes[kind].tail: a list of tail_fields-tuples), flattened."""
    info = SHAPES[node.shape]
    named = tuple(node.shape_params[name] for name in info.params)
    return named + tuple(x for entry in node.shape_params[info.tail] for x in entry) if info.tail else named


def param_run(runs: list[tuple[int, tuple]]) -> tuple[np.ndarray | None, np.ndarray | None]:
    """The flat float64 run of parameters the core reads (Scene.add_shapes' params with
    param_start), from runs of (count, params): each run's params stored once and its
    count shapes all starting there, so instances share them and no shape is padded.
    (None, None) when no shape has parameters."""
    if not any(p for _, p in runs):
        return None, None
    flat, start, at = [], [], 0
    for k, p in runs:
        start.append(np.full(k, at, np.int64))
        flat.extend(p)
        at += len(p)
    return np.array(flat, np.float64), np.concatenate(start)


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
class Node:
    name: str
    where: Where
    matrix: np.ndarray = field(default_factory=lambda: np.eye(4))
    # (child, where the add_child call was) in the order added
    children: list[tuple[Node, Where]] = field(default_factory=list)
    matrix_close: np.ndarray | None = None   # the matrix at shutter close; None: static

    is_geometry = False

    def premultiply(self, m: np.ndarray) -> None:
        self.matrix = m @ self.matrix
        if self.matrix_close is not None:
            self.matrix_close = m @ self.matrix_close

    def move(self, m: np.ndarray) -> None:
        """n:motion: m happens over the shutter (the open matrix stays)."""
        self.matrix_close = m @ (self.matrix if self.matrix_close is None else self.matrix_close)

    def local_for_children(self) -> np.ndarray:
        """The matrix this node's children see (a joint adds its pose)."""
        return self.matrix

    def local_for_children_close(self) -> np.ndarray | None:
        """The same at shutter close, or None for a static node."""
        return self.matrix_close


@dataclass(eq=False)
class JointNode(Node):
    x_range: tuple[float, float, float] = (0.0, 0.0, 0.0)  # min, init, max (degrees)
    y_range: tuple[float, float, float] = (0.0, 0.0, 0.0)
    pose: np.ndarray = field(default_factory=lambda: np.eye(4))  # Ry(yinit) @ Rx(xinit)

    def local_for_children(self) -> np.ndarray:
        return self.pose @ self.matrix

    def local_for_children_close(self) -> np.ndarray | None:
        return None if self.matrix_close is None else self.pose @ self.matrix_close


@dataclass(eq=False)
class GeometryNode(Node):
    shape: str = SPHERE
    # Object-space placement of the canonical shape: an nh primitive's centre and size, or
    # the identity. Applied after the node's own matrix: world = parent * M * shape_matrix.
    shape_matrix: np.ndarray = field(default_factory=lambda: np.eye(4))
    material: Material | None = None
    shape_params: dict = field(default_factory=dict)  # its kind's parameters by name (SHAPES[shape].params)
    mesh: Any = None          # raytracer._core.Mesh for MESH nodes
    mesh_path: str = ""
    texture: Any = None       # raytracer.textures.Texture modulating kd (n:set_texture)
    bump: Any = None          # Texture used as a height map or normal map (n:set_bump)
    bump_strength: float = 1.0

    is_geometry = True


@dataclass(eq=False)
class CsgNode(GeometryNode):
    """gr.union / gr.intersection / gr.difference of two operand nodes. The solid is one
    leaf of the DAG (it has no children of its own); its operands' subtrees are flattened
    into its CSG tree, in its frame. Its material, if set, is that of every leaf surface
    that has none of its own."""

    op: str = "union"
    operands: tuple = ()      # (node, node)
    shape: str = CSG
