"""Motion blur of keyframed nodes (n:keyframes): each instance below one gets its world
matrix at STEPS + 1 evenly spaced times over the shutter, and the core moves it along that
piecewise path (ext/motion/motion.h: a quaternion decomposition at every step, slerped
between them; meshes are Embree instances with that many time steps). So the blur follows
the curve, not the chord between shutter open and close, to within what 32 segments miss:
an arc of angle a over the shutter is cut into chords of a / 32 (the sagitta of an arc of
radius r is r (1 - cos(a / 64)): under 0.5% of r for a half turn).

The matrices come from the DAG itself: for each step every keyframed node's close matrix in
the store is set to its transform at that time (P * K(t) * pre: `pre` its matrix when
n:keyframes was called, K the curves, P what later calls on the node multiplied in), the
store's walk is run again and the moving paths composed as for n:motion. n:motion's close
matrices are taken out meanwhile and put back after; a path that moves by both is refused."""
from __future__ import annotations

import numpy as np

from raytracer.errors import SceneError
from raytracer.scene.transforms import mul

STEPS = 32   # segments over the shutter (Embree allows up to 128)


def shutter_times(t0: float, shutter: tuple[float, float]) -> list[float] | None:
    """The times (seconds) of the steps: the frame's time plus the shutter's open .. close;
    None when the shutter is closed (every keyframed node is where it is at the frame's time)."""
    if not shutter[1] > shutter[0]:
        return None
    return [t0 + shutter[0] + (shutter[1] - shutter[0]) * k / STEPS for k in range(STEPS + 1)]


def _local_at(dag, node_id: int, entry, t: float) -> np.ndarray:
    """(12,) the keyframed node's matrix at time t."""
    kf, pre, at_call, _ = entry
    now = np.array(dag.node(node_id).matrix[:3].reshape(12))
    k_pre = mul(np.array([at_call]), pre[None])[0]
    m = mul(np.array([kf.matrix(t)]), pre[None])[0]
    if np.array_equal(now, k_pre):   # nothing multiplied in since: exactly K(t) * pre
        return m
    sq = np.eye(4)
    sq[:3] = k_pre.reshape(3, 4)
    post = np.eye(4)
    post[:3] = now.reshape(3, 4)
    post = post @ np.linalg.inv(sq)
    return mul(post[:3].reshape(1, 12), m[None])[0]


def keyframe_steps(dag, root_id: int, keyframed: dict, times: list[float], compose, moving_by_motion):
    """(rows, (M, STEPS + 1, 12)): the instances (rows of the walk's order) that move by
    keyframes and their matrices at each time; None if none does. compose(paths, rows' nodes,
    refs) composes close matrices as scene/flatten.py does; moving_by_motion: (N,) bool,
    the rows that move by n:motion."""
    store = dag.store
    *_, xc_ids, xc_blocks, _ = store.arrays()
    ids = np.array(sorted(keyframed), dtype=np.int32)
    if not len(ids):
        return None
    store.set_closes(xc_ids, np.zeros(len(xc_ids), np.int32))
    rows, out = None, []
    try:
        for t in times:
            blocks = store.add_blocks(np.array([_local_at(dag, int(i), keyframed[int(i)], t) for i in ids]))
            store.set_closes(ids, blocks)
            _, node_ids, _, closes, paths = dag.walk(root_id)
            moving = closes >= 0
            if rows is None:
                rows = np.flatnonzero(moving)
                if not len(rows):
                    return None
                both = rows[moving_by_motion[rows]]
                if len(both):
                    node = dag.node(int(node_ids[both[0]]))
                    raise SceneError(f"node '{node.name}' moves both by n:keyframes and by n:motion (on its path); "
                                     "a path may move by one of them only", node.where.path, node.where.line)
            out.append(compose(paths, node_ids[rows] - 1, closes[rows]))
    finally:
        store.set_closes(ids, np.zeros(len(ids), np.int32))
        store.set_closes(xc_ids, xc_blocks)
    return rows, np.stack(out, axis=1)
