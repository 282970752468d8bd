"""Flattening a CSG node into the tree the core solves (ext/csg/csg.h): its operands'
subtrees become leaves with matrices into the CSG node's own frame; a plain node as an
operand is the union of everything under it. One tree is built per CSG node and placed by
one matrix per path to it, like any other primitive."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from raytracer import _core
from raytracer.errors import SceneError
from raytracer.scene.materials import surface_material
from raytracer.scene.nodes import BOX, MESH, SHAPES, NodeRef, param_rows, shape_params
from raytracer.scene.transforms import compose

MAX_CSG_LEAVES = 100_000


@dataclass
class CsgGroup:
    nodes: np.ndarray            # (K, 3) int32: (op, a, b), op a _core.CsgOp (leaf: a is its index)
    root: int
    leaf_kinds: np.ndarray       # (L,) int32 _core.ShapeKind (mesh for meshes)
    leaf_matrices: np.ndarray    # (L, 3, 4) leaf -> CSG frame
    leaf_materials: np.ndarray   # (L,) int32
    leaf_params: np.ndarray      # (L, P) float64
    leaf_meshes: list            # (L,) _core.Mesh or None
    matrices: np.ndarray         # (N, 3, 4) world_from_csg, one per path


def csg_tree(csg: NodeRef, index_of, bounds: bool, bounds_box, matrices: np.ndarray) -> CsgGroup:
    """The tree of `csg`; index_of(material) -> material row; bounds: meshes as boxes."""
    rows: list[tuple[int, int, int]] = []
    kinds, mats, mat_ids, params, meshes = [], [], [], [], []

    def fail(message: str) -> SceneError:
        return SceneError(f"gr.{csg.op} '{csg.name}': {message}", csg.where.path, csg.where.line)

    def leaf(node: NodeRef, m: np.ndarray, inherited: NodeRef | None) -> int:
        if not SHAPES[node.shape].solid:
            raise fail(f"the {node.shape} '{node.name}' bounds no solid and cannot be a CSG operand "
                       "(use a thin box or cylinder)")
        if len(kinds) >= MAX_CSG_LEAVES:
            raise fail(f"more than {MAX_CSG_LEAVES:,} leaves")
        use = node if node.material is not None or inherited is None else inherited
        # A CSG solid's medium (n:set_medium on the CSG node) fills the whole solid.
        mat_ids.append(index_of(surface_material(use, medium=csg.medium)))
        if node.shape == MESH and not bounds:
            kinds.append(_core.ShapeKind.mesh)
            mats.append(compose(m, node.matrix))
            meshes.append(node.mesh)
            params.append(())
        else:
            shape = BOX if node.shape == MESH else node.shape
            obj = bounds_box(node.mesh) if node.shape == MESH else node.shape_matrix
            kinds.append(_core.ShapeKind[shape])
            mats.append(compose(compose(m, node.matrix), obj))
            meshes.append(None)
            params.append(shape_params(node) if node.shape != MESH else ())
        rows.append((_core.CsgOp.leaf, len(kinds) - 1, 0))
        return len(rows) - 1

    def combine(op: int, a: int, b: int) -> int:
        rows.append((op, a, b))
        return len(rows) - 1

    def operand(node: NodeRef, m: np.ndarray, inherited: NodeRef | None, path: list[NodeRef]) -> int | None:
        """Row of the node's solid in frame m (None if it holds no geometry)."""
        if any(p.id == node.id for p in path):
            names = " -> ".join(p.name for p in path[[p.id for p in path].index(node.id):])
            raise fail(f"the CSG operands make a cycle ({names} -> {node.name})")
        path = path + [node]
        if node.shape == "csg":
            inner = node if node.material is not None else inherited
            mm = compose(m, node.matrix)
            return solid(node, mm, inner, path)
        if node.is_geometry:
            return leaf(node, m, inherited)
        mm = compose(m, node.local_for_children())
        parts = [r for c, _ in node.children if (r := operand(c, mm, inherited, path)) is not None]
        # A balanced union keeps the expression shallow however many children there are.
        while len(parts) > 1:
            parts = [combine(_core.CsgOp.union, parts[i], parts[i + 1]) if i + 1 < len(parts) else parts[i]
                     for i in range(0, len(parts), 2)]
        return parts[0] if parts else None

    def solid(node: NodeRef, m: np.ndarray, inherited: NodeRef | None, path: list[NodeRef]) -> int:
        r = [operand(x, m, inherited, path) for x in node.operands]
        for i, x in enumerate(r):
            if x is None:
                raise fail(f"operand {i + 1} ('{node.operands[i].name}') of '{node.name}' holds no geometry")
        return combine(_core.CsgOp[node.op], r[0], r[1])

    root = solid(csg, np.eye(4), csg if csg.material is not None else None, [csg])
    leaf_mats = np.array(mats, dtype=np.float64)[:, :3]
    if not (np.abs(np.linalg.det(leaf_mats[:, :, :3])) > 0).all():
        raise fail("an operand has a singular transform (a scale of 0)")
    prow = param_rows([(1, p) for p in params], min_width=1)
    return CsgGroup(np.array(rows, dtype=np.int32).reshape(-1, 3), root, np.array(kinds, dtype=np.int32),
                    leaf_mats, np.array(mat_ids, dtype=np.int32), prow, meshes, matrices)

