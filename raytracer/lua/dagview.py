"""Python's view of the script's DAG (lua/dag.lua, stored in C++: _core.LuaStore): one node
at a time for messages and CSG operands (scene/nodes.NodeRef), the whole store and the
walk of gr.render in bulk, as numpy arrays, for scene/flatten.py.

The bridge's text codec (CODEC below) turns Lua strings into Python ones; names and chunk
names read from the store go through the same decoding."""
from __future__ import annotations

import codecs
import weakref

import numpy as np

from raytracer.scene import flatten as _flatten
from raytracer.scene import materials as _materials
from raytracer.scene.nodes import NodeRef

CODEC = "rt_text"


def _decode(data, errors="strict"):
    """Lua strings to Python: UTF-8 when they are (scene text); packed data (its first byte
    255) one character a byte; other text that is not UTF-8 with its bad bytes shown as
    \\xNN, rather than refused."""
    try:
        return codecs.utf_8_decode(data, "strict", True)
    except UnicodeDecodeError:
        if bytes(data[:1]) == b"\xff":
            return codecs.latin_1_decode(data)
        return codecs.utf_8_decode(data, "backslashreplace", True)


def _encode(text, errors="strict"):
    return codecs.utf_8_encode(text, "surrogateescape")


def _search(name):
    return codecs.CodecInfo(_encode, _decode, name=CODEC) if name == CODEC else None


codecs.register(_search)


def binary(s: str, dtype) -> np.ndarray:
    """The array a packed string from Lua holds: string.pack's bytes after a first byte 255,
    which UTF-8 never has, so the bridge's codec hands them over whole (marker dropped)."""
    return np.frombuffer(s.encode("latin-1"), dtype, offset=1)


def text(b: bytes) -> str:
    """A string of the store (a name, a chunk name) as the bridge would have decoded it."""
    return _decode(b)[0]


class NodeSources:
    """Names and gr-call lines of a scene's nodes for as long as its Lua state lives: a
    FlatScene holds this, and this holds the DAG only weakly (a render does not keep the
    script's memory; loading with keep_sources does, for rt explain)."""

    def __init__(self, dag: LuaDag):
        self._dag = weakref.ref(dag)
        self.render_path = str(dag.run.display)

    def describe(self, node_id: int | None) -> tuple[str, str, int]:
        dag = self._dag()
        if dag is None or node_id is None:
            return "?", self.render_path, 0
        n = dag.node(node_id)
        return n.name, n.where.path, n.where.line


class LuaDag:
    def __init__(self, run, store, objects: list, surfaces: dict, material_wheres: dict):
        self.run, self.store, self.objects, self.surfaces = run, store, objects, surfaces
        self.material_wheres = material_wheres   # id(Material) -> Where of its gr.material call
        self._sources = NodeSources(self)

    def sources(self) -> NodeSources:
        return self._sources

    def material_where(self, m):
        """Where the gr.material call of m (or of the material a textured one is made from)
        was; None for the default material."""
        w = self.material_wheres.get(id(m))
        if w is None:
            for key, made in list(_materials._WITH_SURFACE.items()):
                if made is m:
                    return self.material_wheres.get(id(key[0]))
        return w

    # -- one node --------------------------------------------------------------------------
    def node(self, node_id: int) -> NodeRef:
        return NodeRef(self, node_id)

    def info(self, node_id: int) -> tuple:
        kind, name, src, line, mat, aux, xf, xc, surf, pose = self.store.info(node_id)
        return kind, text(name), self.run.where(text(src), line), mat, aux, xf, xc, surf, pose

    def matrix(self, block: int) -> tuple:
        return self.store.matrix(block)

    def place(self, k: int) -> tuple:
        return self.store.place(k)

    def children(self, node_id: int) -> list:
        return [(c, self.run.where(text(src), line)) for c, src, line in self.store.children(node_id)]

    def object(self, k: int):
        return self.objects[k]

    def surface(self, node_id: int) -> tuple:
        return self.surfaces.get(node_id, (None, None, 1.0))

    def medium(self, node_id: int):
        """The medium inside a surfaced node (n:set_medium, lua/media.py), or None."""
        return self.run.gr.media_of.get(node_id)

    # -- in bulk ---------------------------------------------------------------------------
    def walk(self, root_id: int) -> tuple:
        """The store's walk: ('cycle', where, ids) | ('instances',) | ('ok', node ids, open
        refs, close refs, path matrices (K, 12))."""
        result = self.store.walk(root_id, _flatten.MAX_INSTANCES)
        if result[0] == "cycle":
            src, line = self.store.decode(result[1])
            return "cycle", self.run.where(text(src), line), list(result[2])
        return result

    def compose(self, nodes, refs, paths, close: bool, sphere: int, box: int, chunk: int):
        """(N, 12) world matrices of leaves (0-based node ids) on their paths (scene/flatten.py)."""
        return self.store.compose(nodes, refs, paths, close, sphere, box, chunk)

    def arrays(self) -> tuple:
        return self.store.arrays()

    def unreached(self) -> tuple[int, NodeRef | None]:
        n, first = self.store.unreached()
        return n, (self.node(first) if first else None)
