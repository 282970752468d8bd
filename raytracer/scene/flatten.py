"""Flattening the DAG: every path from the root to a geometry node becomes one instance
with its world matrix. The core takes instances, never the DAG (Debian's Embree allows one
instance level), so instancing in the scene costs one matrix per path, not a copy of data.

The work is done node by node, not path by path: nodes are put in topological order, the
number of paths to each is counted first (so a scene that expands exponentially is refused
before anything is allocated), and then each node's world matrices for all its paths are
computed at once as one stacked numpy product.

Motion blur: below a moving node (n:motion) each path also gets its world matrix at shutter
close, the same product over the nodes' close matrices (a static node's close matrix is
its matrix), so a moving parent moves its children. Paths with no moving node on them carry
no close matrices at all; FlatScene's *end_matrices are None when nothing moves."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from raytracer import _core
from raytracer.errors import SceneError
from raytracer.scene.csg import CsgGroup, csg_tree
from raytracer.scene.materials import Material, surface_material
from raytracer.scene.nodes import BOX, CSG, MESH, GeometryNode, Node, Where, param_run, shape_params
from raytracer.scene.transforms import scaling, translation

MAX_INSTANCES = 10_000_000   # about 1 GiB of matrices in Python and again in the core


@dataclass
class MeshGroup:
    mesh: object                 # raytracer._core.Mesh
    matrices: np.ndarray         # (K, 3, 4) world_from_object
    materials: np.ndarray        # (K,) int32
    end_matrices: np.ndarray | None = None   # (K, 3, 4) at shutter close, or None: static


@dataclass
class FlatScene:
    shape_kinds: np.ndarray      # (N,) int32, _core.ShapeKind
    shape_matrices: np.ndarray   # (N, 3, 4)
    shape_materials: np.ndarray  # (N,) int32
    mesh_groups: list[MeshGroup] = field(default_factory=list)
    materials: list[Material] = field(default_factory=list)
    shape_params: np.ndarray | None = None   # flat float64: each kind's params in registry order, or None
    shape_param_start: np.ndarray | None = None   # (N,) int64: where each shape's params start in it
    csg_groups: list[CsgGroup] = field(default_factory=list)
    # Motion blur: world matrices at shutter close, the rows of static instances equal to
    # the open ones; None where nothing of that kind moves.
    shape_end_matrices: np.ndarray | None = None          # (N, 3, 4)
    csg_end_matrices: list[np.ndarray | None] = field(default_factory=list)   # per CSG group

    @property
    def moving(self) -> bool:
        return (self.shape_end_matrices is not None or any(e is not None for e in self.csg_end_matrices)
                or any(g.end_matrices is not None for g in self.mesh_groups))

    @property
    def instance_count(self) -> int:
        return (len(self.shape_kinds) + sum(len(g.materials) for g in self.mesh_groups)
                + sum(len(g.matrices) for g in self.csg_groups))


def _bounds_box(mesh) -> np.ndarray:
    """Object matrix taking the unit cube onto a mesh's bounding box (flat axes padded)."""
    lo, hi = (np.array(b, dtype=np.float64) for b in mesh.bounds)
    ext = hi - lo
    pad = 1e-3 * max(float(ext.max()), 1e-9)
    ext = np.where(ext > 0, ext, pad)
    lo = np.where(hi - lo > 0, lo, lo - pad / 2)
    return translation(*lo) @ scaling(*ext)


def _topological_order(root: Node) -> list[Node]:
    """Nodes reachable from root, parents before children. A cycle is reported at the
    add_child call that closed it."""
    order: list[Node] = []
    state: dict[int, int] = {}          # id -> 1 on the current path, 2 finished
    path: list[Node] = []
    stack: list[tuple[Node, int, Where | None]] = [(root, 0, None)]
    while stack:
        node, i, added_at = stack.pop()
        if i == 0:
            mark = state.get(id(node))
            if mark == 2:
                continue
            if mark == 1:
                names = [n.name for n in path[[id(p) for p in path].index(id(node)):]]
                at = added_at or node.where
                raise SceneError(f"add_child makes a cycle: node '{node.name}' is its own ancestor "
                                 f"({' -> '.join(names)} -> {node.name})", at.path, at.line)
            state[id(node)] = 1
            path.append(node)
        if i < len(node.children):
            stack.append((node, i + 1, added_at))
            child, where = node.children[i]
            stack.append((child, 0, where))
        else:
            state[id(node)] = 2
            path.pop()
            order.append(node)
    order.reverse()
    return order


def _check_invertible(matrices: np.ndarray, node: GeometryNode) -> None:
    """The core intersects in object space, through the inverse of each world matrix."""
    if len(matrices) and not (np.abs(np.linalg.det(matrices[:, :, :3])) > 0).all():
        raise SceneError(f"node '{node.name}' has a singular transform (a scale of 0 flattens it to nothing); "
                         "use a small non-zero scale", node.where.path, node.where.line)


def _check_csg_operands_static(csg: Node) -> None:
    """Operands are placed in their solid's frame once; the solid (or a node above it) moves."""
    seen, stack = set(), list(csg.operands)
    while stack:
        n = stack.pop()
        if id(n) in seen:
            continue
        seen.add(id(n))
        if n.matrix_close is not None:
            raise SceneError(f"node '{n.name}' moves (n:motion) inside the CSG solid '{csg.name}'; the operands "
                             "of a solid cannot move: give the motion to the solid or to a node above it",
                             n.where.path, n.where.line)
        stack.extend(c for c, _ in n.children)
        stack.extend(getattr(n, "operands", ()))


def _cat_pairs(parts: list[tuple[np.ndarray, np.ndarray | None]]) -> tuple[np.ndarray, np.ndarray | None]:
    """Stacked open matrices of every incoming path, and the close ones if any path moves."""
    if len(parts) == 1:
        return parts[0]
    opens = np.concatenate([o for o, _ in parts])
    if all(c is None for _, c in parts):
        return opens, None
    return opens, np.concatenate([o if c is None else c for o, c in parts])


def flatten(root: Node, render_where: Where, bounds: bool = False) -> FlatScene:
    """Instances of everything under `root`; `bounds` draws each mesh as its bounding box."""
    order = _topological_order(root)

    # Count paths first: refuse a scene that expands beyond MAX_INSTANCES before allocating.
    paths = {id(root): 1}
    total = 0
    for node in order:
        k = paths[id(node)]
        if node.is_geometry:
            total += k
            if total > MAX_INSTANCES:
                raise SceneError(f"gr.render: the scene expands to more than {MAX_INSTANCES:,} instances "
                                 "(a node added many times over many levels multiplies); instance less deeply",
                                 render_where.path, render_where.line)
        for child, _ in node.children:
            paths[id(child)] = paths.get(id(child), 0) + k

    # World matrices of every path into each node, parents' first.
    incoming: dict[int, list[tuple[np.ndarray, np.ndarray | None]]] = {id(root): [(np.eye(4)[None], None)]}
    materials: list[Material] = []
    material_index: dict[int, int] = {}
    kinds, shape_mats, shape_material, params, shape_ends = [], [], [], [], []
    groups: dict[int, tuple[object, list[np.ndarray], list[np.ndarray], list]] = {}
    csg_groups: list[CsgGroup] = []
    csg_ends: list[np.ndarray | None] = []

    def index_of(m: Material) -> int:
        if id(m) not in material_index:
            material_index[id(m)] = len(materials)
            materials.append(m)
        return material_index[id(m)]

    for node in order:
        parent_worlds, parent_close = _cat_pairs(incoming.pop(id(node)))
        moving = parent_close is not None or node.matrix_close is not None

        def at_close(local: np.ndarray, local_close: np.ndarray | None) -> np.ndarray | None:
            """World matrices at shutter close of this node's paths (None if none moves)."""
            if not moving:
                return None
            pc = parent_worlds if parent_close is None else parent_close
            world = (pc @ (local if local_close is None else local_close))[:, :3]
            _check_invertible(world, node)
            return world

        if node.is_geometry and node.shape == CSG:
            world = (parent_worlds @ node.matrix)[:, :3]
            _check_invertible(world, node)
            _check_csg_operands_static(node)
            csg_groups.append(csg_tree(node, index_of, bounds, _bounds_box, world))
            csg_ends.append(at_close(node.matrix, node.matrix_close))
        elif node.is_geometry:
            mat_ids = np.full(len(parent_worlds), index_of(surface_material(node)), dtype=np.int32)
            if node.shape == MESH and not bounds:
                world = (parent_worlds @ node.matrix)[:, :3]
                _check_invertible(world, node)
                entry = groups.setdefault(id(node.mesh), (node.mesh, [], [], []))
                entry[1].append(world)
                entry[2].append(mat_ids)
                entry[3].append(at_close(node.matrix, node.matrix_close))
            else:
                shape = BOX if node.shape == MESH else node.shape
                obj = _bounds_box(node.mesh) if node.shape == MESH else node.shape_matrix
                world = (parent_worlds @ (node.matrix @ obj))[:, :3]
                _check_invertible(world, node)
                kinds.append(np.full(len(world), _core.ShapeKind[shape], dtype=np.int32))
                shape_mats.append(world)
                shape_material.append(mat_ids)
                params.append((len(world), shape_params(node) if node.shape != MESH else ()))
                shape_ends.append(at_close(node.matrix @ obj,
                                           None if node.matrix_close is None else node.matrix_close @ obj))
        if node.children:
            child_worlds = parent_worlds @ node.local_for_children()
            child_close = None
            if moving:
                lc = node.local_for_children_close()
                child_close = (parent_worlds if parent_close is None else parent_close) @ \
                    (node.local_for_children() if lc is None else lc)
            for child, _ in node.children:
                incoming.setdefault(id(child), []).append((child_worlds, child_close))

    def cat(arrays, shape, dtype):
        return np.concatenate(arrays).astype(dtype, copy=False) if arrays else np.zeros(shape, dtype)

    def ends(opens: list[np.ndarray], closes: list[np.ndarray | None]) -> np.ndarray | None:
        """Close matrices of a kind, or None when none of its instances moves."""
        if all(c is None for c in closes):
            return None
        return np.concatenate([o if c is None else c for o, c in zip(opens, closes)]).astype(np.float64, copy=False)

    mesh_groups = [MeshGroup(mesh, cat(ms, (0, 3, 4), np.float64), cat(ids, (0,), np.int32), ends(ms, es))
                   for mesh, ms, ids, es in groups.values()]
    flat_params, param_start = param_run(params)
    return FlatScene(cat(kinds, (0,), np.int32), cat(shape_mats, (0, 3, 4), np.float64),
                     cat(shape_material, (0,), np.int32), mesh_groups, materials,
                     shape_params=flat_params, shape_param_start=param_start, csg_groups=csg_groups,
                     shape_end_matrices=ends(shape_mats, shape_ends), csg_end_matrices=csg_ends)

