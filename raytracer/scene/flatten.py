"""Flattening the DAG: every path from the root to a geometry node becomes one instance
with its world matrix. The core takes instances, never the DAG (Debian's Embree allows one
instance level), so instancing in the scene costs one matrix per path, not a copy of data.

The DAG is built by Lua (lua/dag.lua) into a store in C++ (_core.LuaStore). Its walk
(ext/bindings/lua_walk.cpp) puts the nodes in topological order, reports a cycle at the
add_child that closed it, counts the paths into each node first (a scene that expands too
far is refused before anything is allocated) and gives, for every instance, its node and the matrix of the path into it. Here the instances'
world matrices are composed in bulk: world = path * (node matrix * placement), with numpy,
entry by entry in a fixed order and no fused multiply-add (the same sums as the
store's mul), so the bits are the same on every machine.

Motion blur: below a moving node (n:motion) each path also gets its world matrix at shutter
close, the same product over the close matrices (a static node's close matrix is its
matrix). FlatScene's *end_matrices are None when nothing of that kind moves."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from raytracer.errors import SceneError
from raytracer.scene.csg import CsgGroup, csg_tree
from raytracer.scene.keyframe_steps import keyframe_steps
from raytracer.scene.materials import Material, surface_material
from raytracer.scene.nodes import KIND_CODES, SHAPES, NodeRef, Where, param_run, shape_params
from raytracer.scene.transforms import mul

MAX_INSTANCES = 10_000_000   # about 1 GiB of matrices in Python and again in the core
MESH, CSG = KIND_CODES["mesh"], KIND_CODES["csg"]
SPHERE, BOX = KIND_CODES["sphere"], KIND_CODES["box"]
PARAM_KINDS = [KIND_CODES[k] for k, s in SHAPES.items() if s.params or s.tail]
CHUNK = 1 << 16   # leaves composed at a time: temporaries stay small


@dataclass
class MeshGroup:
    mesh: object                 # raytracer._core.Mesh
    matrices: np.ndarray         # (K, 3, 4) world_from_object
    materials: np.ndarray        # (K,) int32
    end_matrices: np.ndarray | None = None   # (K, 3, 4) at shutter close, or None: static
    nodes: np.ndarray | None = None          # (K,) int32: each instance's node (FlatScene.instance_source)
    steps: tuple | None = None               # keyframed: (rows (M,) int64, (M, STEPS, 3, 4)), or None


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
    # Keyframed motion blur (scene/keyframe_steps.py): the rows that move along a curve and
    # their matrices at the steps after shutter open, (rows (M,) int64, (M, STEPS, 3, 4)).
    shape_steps: tuple | None = None
    csg_steps: list[tuple | None] = field(default_factory=list)   # per CSG group
    keyframe_shutter: tuple | None = None   # the shutter the steps were made for (keyframed scenes)
    # Where each instance and material came from (rt explain): the node of each shape and
    # of each CSG group, the gr.material call of each material, and the script's DAG
    # (names, lines), held weakly: a scene keeps its Lua state only when loaded to say so.
    shape_nodes: np.ndarray | None = None      # (N,) int32
    csg_nodes: list[int] = field(default_factory=list)
    material_wheres: list[Where | None] = field(default_factory=list)
    sources: object = None                     # NodeSources
    # Set by a caller that renders each job once (the rt command): the core's scene then
    # takes the shapes' arrays and this copy lets them go before the BVH is built, which
    # is the peak of a big scene's memory (about 100 bytes a shape).
    single_use: bool = False
    released: bool = False

    def instance_source(self, kind: str, index: int) -> tuple[str, str, int]:
        """(name, path, line) of the gr call that made instance `index` of `kind` ('shape',
        'csg', 'mesh'), numbered as the core numbers them: shapes, then each CSG group's
        instances, then each mesh group's, in order."""
        node = None
        if kind == "shape" and self.shape_nodes is not None:
            node = int(self.shape_nodes[index])
        elif kind == "csg":
            for g, n in zip(self.csg_groups, self.csg_nodes):
                if index < len(g.matrices):
                    node = n
                    break
                index -= len(g.matrices)
        elif kind == "mesh":
            for g in self.mesh_groups:
                if index < len(g.materials):
                    node = None if g.nodes is None else int(g.nodes[index])
                    break
                index -= len(g.materials)
        return self.sources.describe(node) if self.sources is not None else ("?", "?", 0)

    def material_source(self, index: int) -> tuple[str, int]:
        """(path, line) of the gr.material call of material `index` ('?', 0: the default)."""
        w = self.material_wheres[index] if index < len(self.material_wheres) else None
        return (w.path, w.line) if w is not None else ("?", 0)

    @property
    def moving(self) -> bool:
        return (self.shape_end_matrices is not None or any(e is not None for e in self.csg_end_matrices)
                or any(g.end_matrices is not None or g.steps is not None for g in self.mesh_groups)
                or self.shape_steps is not None or any(s is not None for s in self.csg_steps))

    @property
    def instance_count(self) -> int:
        return (len(self.shape_kinds) + sum(len(g.materials) for g in self.mesh_groups)
                + sum(len(g.matrices) for g in self.csg_groups))


def bounds_box(mesh) -> np.ndarray:
    """Object matrix (4x4) taking the unit cube onto a mesh's bounding box (flat axes padded)."""
    lo, hi = (np.array(b, dtype=np.float64) for b in mesh.bounds)
    ext = hi - lo
    pad = 1e-3 * max(float(ext.max()), 1e-9)
    ext = np.where(ext > 0, ext, pad)
    lo = np.where(hi - lo > 0, lo, lo - pad / 2)
    m = np.eye(4)
    m[0, 0], m[1, 1], m[2, 2] = ext
    m[:3, 3] = lo + 0.0
    return m


def _det3(m: np.ndarray) -> np.ndarray:
    """Determinants of the 3x3 parts of (N, 12) matrices, in a fixed order."""
    a, b, c, d, e, f, g, h, i = (m[:, k] for k in (0, 1, 2, 4, 5, 6, 8, 9, 10))
    return a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g)


class _Store:
    """The Lua store in bulk (lua/dag.lua's arrays), with each node's local matrix."""

    def __init__(self, dag, bounds: bool):
        kind, mat, xf, aux, ms, places, xc_ids, xc_blocks, surf = dag.arrays()
        self.kind, self.mat, self.xf, self.aux = kind, mat, xf, aux
        self.ms = np.concatenate([np.eye(4)[:3].reshape(1, 12), ms.reshape(-1, 12)])   # block 0: identity
        self.places = places.reshape(-1, 4)
        self.xc = np.zeros(len(kind), np.int32)
        self.xc[xc_ids - 1] = xc_blocks
        self.surf = surf
        self.dag, self.bounds = dag, bounds
        self._boxes: dict[int, np.ndarray] = {}

    def obj(self, nodes: np.ndarray) -> np.ndarray | None:
        """(N, 12) object placements of these nodes (None: all identity): nh centre and size,
        a mesh's bounding box in bounds mode."""
        k, aux = self.kind[nodes], self.aux[nodes]
        placed = ((k == SPHERE) | (k == BOX)) & (aux > 0)
        boxed = (k == MESH) & self.bounds
        if not placed.any() and not boxed.any():
            return None
        out = np.tile(np.eye(4)[:3].reshape(12), (len(nodes), 1))
        if placed.any():
            p = self.places[aux[placed] - 1]
            rows = out[placed]
            rows[:, 0] = rows[:, 5] = rows[:, 10] = p[:, 3]
            rows[:, 3], rows[:, 7], rows[:, 11] = p[:, 0] + 0.0, p[:, 1] + 0.0, p[:, 2] + 0.0
            out[placed] = rows
        for i in np.flatnonzero(boxed):
            a = int(aux[i])
            if a not in self._boxes:
                self._boxes[a] = bounds_box(self.dag.object(a).mesh)[:3].reshape(12)
            out[i] = self._boxes[a]
        return out

    def local(self, nodes: np.ndarray, close: bool) -> np.ndarray:
        """(N, 12) node matrix * placement (meshes and CSG solids: the node matrix alone)."""
        blocks = self.xf[nodes]
        if close:
            blocks = np.where(self.xc[nodes] > 0, self.xc[nodes], blocks)
        m = self.ms[blocks]
        obj = self.obj(nodes)
        if obj is None:
            return m
        moved = blocks > 0
        if moved.any():
            obj[moved] = mul(m[moved], obj[moved])
        return obj


def _compose(store: _Store, paths: np.ndarray, nodes: np.ndarray, refs: np.ndarray, close: bool) -> np.ndarray:
    """(N, 12) world matrices: path matrix (ref 0: identity) * local. The store composes
    them (the same sums, chunk by chunk), but for meshes drawn as their bounding boxes."""
    if not (store.bounds and (store.kind[nodes] == MESH).any()):
        return store.dag.compose(nodes, refs, paths, close, SPHERE, BOX, CHUNK)
    return _compose_numpy(store, paths, nodes, refs, close)


def _compose_numpy(store: _Store, paths: np.ndarray, nodes: np.ndarray, refs: np.ndarray, close: bool) -> np.ndarray:
    """_compose in numpy, for any store."""
    out = np.empty((len(nodes), 12))
    for s in range(0, len(nodes), CHUNK):
        n, r = nodes[s:s + CHUNK], refs[s:s + CHUNK]
        loc = store.local(n, close)
        moved = r > 0
        if moved.any():
            loc[moved] = mul(paths[r[moved] - 1], loc[moved])
        out[s:s + CHUNK] = loc
    return out


def _pick(steps, idx: np.ndarray) -> tuple | None:
    """The keyframe steps of the instances idx (sorted rows): (positions in idx, (M, STEPS, 3, 4))."""
    if steps is None or not len(idx):
        return None
    rows, mats = steps
    pos = np.minimum(np.searchsorted(idx, rows), len(idx) - 1)
    ok = idx[pos] == rows
    if not ok.any():
        return None
    return pos[ok].astype(np.int64), np.ascontiguousarray(mats[ok, 1:]).reshape(int(ok.sum()), -1, 3, 4)


def flatten(dag, root: NodeRef, render_where: Where, bounds: bool = False, keyframes=None) -> FlatScene:
    """Instances of everything under `root`; `bounds` draws each mesh as its bounding box.
    dag: lua/dagview.py's LuaDag (walk, arrays, node, object, surface). keyframes: (keyframed
    nodes, step times or None, shutter) from lua/animate.py, or None."""
    walked = dag.walk(root.id)
    if walked[0] == "cycle":
        _, at, ids = walked
        names = [dag.node(i).name for i in ids]
        raise SceneError(f"add_child makes a cycle: node '{names[0]}' is its own ancestor "
                         f"({' -> '.join(names)} -> {names[0]})", at.path, at.line)
    if walked[0] == "instances":
        raise SceneError(f"gr.render: the scene expands to more than {MAX_INSTANCES:,} instances "
                         "(a node added many times over many levels multiplies); instance less deeply",
                         render_where.path, render_where.line)
    _, node_ids, opens, closes, paths = walked
    store = _Store(dag, bounds)
    nodes = node_ids - 1
    world = _compose(store, paths, nodes, opens, close=False)
    moving = closes >= 0
    close = world.copy() if moving.any() else None
    if close is not None:
        close[moving] = _compose(store, paths, nodes[moving], closes[moving], close=True)
    steps, keyframed = None, False
    if keyframes is not None:   # with the shutter closed, one walk says whether a keyframed node is drawn
        nodes_kf, times, _ = keyframes
        steps = keyframe_steps(dag, root.id, nodes_kf, times or [0.0],
                               lambda p, n, r: _compose(_Store(dag, bounds), p, n, r, close=True),
                               moving if times else np.zeros(len(moving), bool))
        keyframed = steps is not None
        if times is None:
            steps = None
        if steps is not None:
            world[steps[0]] = steps[1][:, 0]
    kinds = store.kind[nodes]

    # A singular matrix is reported at the first instance (in order) that has one, after the
    # CSG solids before it, which report their own errors first.
    singular = ~(np.abs(_det3(world)) > 0)
    if close is not None:
        singular |= ~(np.abs(_det3(close)) > 0)
    first_singular = int(np.argmax(singular)) if singular.any() else len(nodes)

    materials: list[Material] = []
    material_index: dict[int, int] = {}

    def index_of(m: Material) -> int:
        if id(m) not in material_index:
            material_index[id(m)] = len(materials)
            materials.append(m)
        return material_index[id(m)]

    # Materials in the order first used: each instance's own (a surfaced node's is its own
    # material with its texture), and a CSG solid's leaves' at the solid's place.
    keys = store.mat[nodes].astype(np.int64)
    surfaced = np.isin(node_ids, store.surf)
    keys[surfaced] = -2 - node_ids[surfaced].astype(np.int64)
    is_csg = kinds == CSG
    uniq, first = np.unique(np.where(is_csg, np.iinfo(np.int64).max, keys), return_index=True)
    csg_starts = np.flatnonzero(is_csg & np.r_[True, node_ids[1:] != node_ids[:-1]])
    events = sorted([(int(f), "key", int(k)) for k, f in zip(uniq, first) if not is_csg[f]]
                    + [(int(s), "csg", 0) for s in csg_starts])
    key_index: dict[int, int] = {}
    csg_groups: list[CsgGroup] = []
    csg_ends: list[np.ndarray | None] = []
    csg_steps: list[tuple | None] = []
    for at, what, key in events:
        if what == "key":
            key_index[key] = index_of(_material_of(dag, key))
            continue
        if at >= first_singular:
            break
        end = at + 1
        while end < len(nodes) and node_ids[end] == node_ids[at]:
            end += 1
        csg = dag.node(int(node_ids[at]))
        _check_csg_operands_static(csg)
        csg_groups.append(csg_tree(csg, index_of, bounds, bounds_box, world[at:end].reshape(-1, 3, 4)))
        csg_ends.append(None if close is None or not moving[at:end].any() else close[at:end].reshape(-1, 3, 4))
        csg_steps.append(_pick(steps, np.arange(at, end)))
    if first_singular < len(nodes):
        node = dag.node(int(node_ids[first_singular]))
        raise SceneError(f"node '{node.name}' has a singular transform (a scale of 0 flattens it to nothing); "
                         "use a small non-zero scale", node.where.path, node.where.line)
    lookup = np.vectorize(key_index.__getitem__, otypes=[np.int32]) if key_index else None
    mat_ids = np.zeros(len(nodes), np.int32)
    if lookup is not None and (~is_csg).any():
        u, inverse = np.unique(keys[~is_csg], return_inverse=True)
        mat_ids[~is_csg] = lookup(u)[inverse]

    is_mesh = (kinds == MESH) & (not bounds)
    is_shape = ~is_csg & ~is_mesh
    mesh_groups = _mesh_groups(dag, store, nodes, is_mesh, world, close, moving, mat_ids, steps)
    shape_kinds = np.where(kinds[is_shape] == MESH, BOX, kinds[is_shape]).astype(np.int32)
    shape_ends = None
    if close is not None and moving[is_shape].any():
        shape_ends = close[is_shape].reshape(-1, 3, 4)
    flat_params, param_start = _params(dag, store, nodes[is_shape], shape_kinds)
    every = bool(is_shape.all())   # the common case: no copies of the big arrays
    return FlatScene(shape_kinds, (world if every else world[is_shape]).reshape(-1, 3, 4),
                     mat_ids if every else mat_ids[is_shape], mesh_groups, materials,
                     shape_params=flat_params, shape_param_start=param_start, csg_groups=csg_groups,
                     shape_end_matrices=shape_ends, csg_end_matrices=csg_ends,
                     shape_steps=_pick(steps, np.flatnonzero(is_shape)), csg_steps=csg_steps,
                     keyframe_shutter=keyframes[2] if keyframed else None,
                     shape_nodes=node_ids if every else node_ids[is_shape],
                     csg_nodes=[int(node_ids[s]) for s in csg_starts[:len(csg_groups)]],
                     material_wheres=[dag.material_where(m) for m in materials], sources=dag.sources())


def _material_of(dag, key: int) -> Material:
    """The Material of a material key: a material's id, -1 the default, -2 - id a
    surfaced node's own."""
    if key <= -2:
        return surface_material(dag.node(-2 - key))
    return surface_material(_Plain(None if key < 0 else dag.object(key)))


class _Plain:
    """A node with a material and no texture, for surface_material."""

    def __init__(self, material):
        self.material = material


def _mesh_groups(dag, store, nodes, is_mesh, world, close, moving, mat_ids, steps) -> list[MeshGroup]:
    """One group per distinct core mesh, in the order first instanced."""
    idx = np.flatnonzero(is_mesh)
    if not len(idx):
        return []
    aux = store.aux[nodes[idx]]
    by_mesh: dict[int, list] = {}
    group_of_aux: dict[int, int] = {}
    for a in dict.fromkeys(aux.tolist()):
        mesh = dag.object(a).mesh
        group_of_aux[a] = list(by_mesh).index(id(mesh)) if id(mesh) in by_mesh else len(by_mesh)
        by_mesh.setdefault(id(mesh), [mesh])
    group = np.vectorize(group_of_aux.__getitem__, otypes=[np.int64])(aux)
    out = []
    for g, (mesh,) in enumerate(by_mesh.values()):
        rows = idx[group == g]
        ends = None
        if close is not None and moving[rows].any():
            ends = close[rows].reshape(-1, 3, 4)
        out.append(MeshGroup(mesh, world[rows].reshape(-1, 3, 4), mat_ids[rows], ends, nodes=nodes[rows] + 1,
                             steps=_pick(steps, rows)))
    return out


def _params(dag, store, nodes, kinds) -> tuple[np.ndarray | None, np.ndarray | None]:
    """The shapes' parameter run (param_run): stored once per node, its instances sharing it."""
    if not np.isin(kinds, PARAM_KINDS).any():
        return None, None
    starts = np.r_[True, nodes[1:] != nodes[:-1]]
    run_nodes = nodes[starts]
    counts = np.diff(np.r_[np.flatnonzero(starts), len(nodes)])
    runs = []
    for n, k in zip(run_nodes.tolist(), counts.tolist()):
        node = dag.node(n + 1)
        runs.append((k, shape_params(node) if node.shape != "mesh" else ()))
    return param_run(runs)


def _check_csg_operands_static(csg: NodeRef) -> None:
    """Operands are placed in their solid's frame once; the solid (or a node above it) moves."""
    seen, stack = set(), list(csg.operands)
    while stack:
        n = stack.pop()
        if n.id in seen:
            continue
        seen.add(n.id)
        if n.matrix_close is not None:
            raise SceneError(f"node '{n.name}' moves (n:motion) inside the CSG solid '{csg.name}'; the operands "
                             "of a solid cannot move: give the motion to the solid or to a node above it",
                             n.where.path, n.where.line)
        stack.extend(c for c, _ in n.children)
        if n.shape == "csg":
            stack.extend(n.operands)
