"""Scene DAG nodes. Every gr transform call pre-multiplies the node's matrix
(M <- T * M), so calls act in the order written, each in the parent's frame."""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from raytracer.scene.materials import Material

# Geometry kinds; the analytic ones match the core's ShapeKind values.
SPHERE, BOX, MESH = "sphere", "box", "mesh"
CORE_SHAPE_KIND = {SPHERE: 0, BOX: 1}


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
    children: list[tuple["Node", Where]] = field(default_factory=list)

    is_geometry = False

    def premultiply(self, m: np.ndarray) -> None:
        self.matrix = m @ self.matrix

    def local_for_children(self) -> np.ndarray:
        """The matrix this node's children see (a joint adds its pose)."""
        return self.matrix


@dataclass(eq=False)
class JointNode(Node):
    x_range: tuple[float, float, float] = (0.0, 0.0, 0.0)  # min, init, max (degrees)
    y_range: tuple[float, float, float] = (0.0, 0.0, 0.0)
    pose: np.ndarray = field(default_factory=lambda: np.eye(4))  # Ry(yinit) @ Rx(xinit)

    def local_for_children(self) -> np.ndarray:
        return self.pose @ self.matrix


@dataclass(eq=False)
class GeometryNode(Node):
    shape: str = SPHERE
    # Object-space placement of the canonical shape: an nh primitive's centre and size, or
    # the identity. Applied after the node's own matrix: world = parent * M * shape_matrix.
    shape_matrix: np.ndarray = field(default_factory=lambda: np.eye(4))
    material: Material | None = None
    mesh: Any = None          # raytracer._core.Mesh for MESH nodes
    mesh_path: str = ""
    texture: Any = None       # raytracer.textures.Texture modulating kd (n:set_texture)
    bump: Any = None          # Texture used as a height map or normal map (n:set_bump)
    bump_strength: float = 1.0

    is_geometry = True
