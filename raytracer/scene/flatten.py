"""Flattening the DAG: every path from the root to a geometry node becomes one instance
with its world matrix. The core takes instances, never the DAG (Debian's Embree allows one
instance level), so instancing in the scene costs one matrix per path, not a copy of data."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from raytracer.errors import SceneError
from raytracer.scene.materials import DEFAULT_MATERIAL, Material
from raytracer.scene.nodes import BOX, CORE_SHAPE_KIND, MESH, GeometryNode, Node, Where
from raytracer.scene.transforms import scaling, translation

MAX_INSTANCES = 50_000_000


@dataclass
class MeshGroup:
    mesh: object                 # raytracer._core.Mesh
    matrices: np.ndarray         # (K, 3, 4) world_from_object
    materials: np.ndarray        # (K,) int32


@dataclass
class FlatScene:
    shape_kinds: np.ndarray      # (N,) int32, core ShapeKind
    shape_matrices: np.ndarray   # (N, 3, 4)
    shape_materials: np.ndarray  # (N,) int32
    mesh_groups: list[MeshGroup] = field(default_factory=list)
    materials: list[Material] = field(default_factory=list)

    @property
    def instance_count(self) -> int:
        return len(self.shape_kinds) + sum(len(g.materials) for g in self.mesh_groups)

    def material_rows(self) -> np.ndarray:
        return np.array([m.row() for m in self.materials], dtype=np.float64).reshape(-1, 10)


def _bounds_box(mesh) -> np.ndarray:
    """Object matrix taking the unit cube onto a mesh's bounding box (flat axes padded)."""
    lo, hi = (np.array(b, dtype=np.float64) for b in mesh.bounds)
    ext = hi - lo
    pad = 1e-3 * max(float(ext.max()), 1e-9)
    ext = np.where(ext > 0, ext, pad)
    lo = np.where(hi - lo > 0, lo, lo - pad / 2)
    return translation(*lo) @ scaling(*ext)


def _check_invertible(matrices: np.ndarray, owners: list[GeometryNode]) -> None:
    """The core intersects in object space, through the inverse of each world matrix."""
    if not len(matrices):
        return
    bad = np.flatnonzero(~(np.abs(np.linalg.det(matrices[:, :, :3])) > 0))
    if len(bad):
        n = owners[int(bad[0])]
        raise SceneError(f"node '{n.name}' has a singular transform (a scale of 0 flattens it to nothing); "
                         "use a small non-zero scale", n.where.path, n.where.line)


def flatten(root: Node, render_where: Where, bounds: bool = False) -> FlatScene:
    """Instances of everything under `root`. A cycle is reported at the add_child call
    that closed it; `bounds` draws each mesh as its bounding box."""
    kinds: list[int] = []
    shape_mats: list[np.ndarray] = []
    shape_material: list[int] = []
    groups: dict[int, tuple[object, list[np.ndarray], list[int], list[GeometryNode]]] = {}
    materials: list[Material] = []
    material_index: dict[int, int] = {}
    owners: list[GeometryNode] = []  # per shape instance, for error messages

    def material_of(node: GeometryNode) -> int:
        m = node.material or DEFAULT_MATERIAL
        k = id(m)
        if k not in material_index:
            material_index[k] = len(materials)
            materials.append(m)
        return material_index[k]

    on_path: set[int] = set()
    path_ids: list[int] = []
    path_names: list[str] = []
    count = 0
    # Explicit stack: (node, parent world, where it was added); None marks leaving a node.
    stack: list = [(root, np.eye(4), None)]
    while stack:
        item = stack.pop()
        if item is None:
            node_id = path_ids.pop()
            on_path.discard(node_id)
            path_names.pop()
            continue
        node, parent_world, added_at = item
        if id(node) in on_path:
            cycle = " -> ".join(path_names[path_ids.index(id(node)):])
            at = added_at or node.where
            raise SceneError(f"add_child makes a cycle: node '{node.name}' is its own ancestor ({cycle} -> {node.name})",
                             at.path, at.line)
        if node.is_geometry:
            count += 1
            if count > MAX_INSTANCES:
                raise SceneError(f"the scene expands to more than {MAX_INSTANCES:,} instances; "
                                 "instancing is too deep", render_where.path, render_where.line)
            world = parent_world @ node.matrix
            if node.shape == MESH and not bounds:
                entry = groups.setdefault(id(node.mesh), (node.mesh, [], [], []))
                entry[1].append(world[:3])
                entry[2].append(material_of(node))
                entry[3].append(node)
            else:
                shape = BOX if node.shape == MESH else node.shape
                obj = _bounds_box(node.mesh) if node.shape == MESH else node.shape_matrix
                kinds.append(CORE_SHAPE_KIND[shape])
                shape_mats.append((world @ obj)[:3])
                shape_material.append(material_of(node))
                owners.append(node)
        if node.children:
            child_world = parent_world @ node.local_for_children()
            on_path.add(id(node))
            path_ids.append(id(node))
            path_names.append(node.name)
            stack.append(None)
            for child, where in reversed(node.children):
                stack.append((child, child_world, where))

    shape_matrices = np.array(shape_mats, dtype=np.float64).reshape(-1, 3, 4)
    _check_invertible(shape_matrices, owners)
    mesh_groups = []
    for mesh, mats, mat_ids, nodes in groups.values():
        m = np.array(mats, dtype=np.float64).reshape(-1, 3, 4)
        _check_invertible(m, nodes)
        mesh_groups.append(MeshGroup(mesh, m, np.array(mat_ids, dtype=np.int32)))
    return FlatScene(np.array(kinds, dtype=np.int32), shape_matrices,
                     np.array(shape_material, dtype=np.int32), mesh_groups, materials)
