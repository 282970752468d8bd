"""Python's view of the script's DAG (lua/dag.lua): one node at a time for messages and CSG
operands (scene/nodes.NodeRef), the whole store in bulk for scene/flatten.py.

Bulk data crosses from Lua as packed strings (string.pack). The bridge's text codec
(BINARY below) decodes a string that is not UTF-8 byte for byte, and dag.lua starts every
packed string with byte 255, which UTF-8 never has, so the bytes arrive whole."""
from __future__ import annotations

import codecs
import weakref

import numpy as np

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
    """The array a packed string of dag.lua's holds (its marker byte dropped)."""
    return np.frombuffer(s.encode("latin-1"), dtype, offset=1)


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
    def __init__(self, run, lua_dag, objects: list, surfaces: dict, material_wheres: dict):
        self.run, self.D, self.objects, self.surfaces = run, lua_dag, objects, surfaces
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
        kind, name, src, line, mat, aux, xf, xc, surf, pose = self.D.info(node_id)
        return kind, name, self.run.where(src, line), mat, aux, xf, xc, surf, pose

    def matrix(self, block: int) -> tuple:
        return self.D.matrix(block)

    def place(self, k: int) -> tuple:
        return self.D.place(k)

    def children(self, node_id: int) -> list:
        flat = list(self.D.children(node_id).values())
        return [(flat[i], self.run.where(flat[i + 1], flat[i + 2])) for i in range(0, len(flat), 3)]

    def object(self, k: int):
        return self.objects[k]

    def surface(self, node_id: int) -> tuple:
        return self.surfaces.get(node_id, (None, None, 1.0))

    def medium(self, node_id: int):
        """The medium inside a surfaced node (n:set_medium, lua/media.py), or None."""
        return self.run.gr.media_of.get(node_id)

    # -- in bulk ---------------------------------------------------------------------------
    def walk(self, root_id: int) -> tuple:
        """lua/flatten.lua's walk: ('cycle', where, ids) | ('instances',) | ('ok', node ids,
        open refs, close refs, path matrices (K, 12))."""
        parts: list[tuple] = []

        def sink(nodes, opens, closes, count):
            parts.append((binary(nodes, np.int32), binary(opens, np.int32), binary(closes, np.int32)))

        result = self.D.flatten(root_id, sink)
        status, a, b = (((result,) if isinstance(result, str) else tuple(result)) + (None, None))[:3]
        if status == "cycle":
            src, line = self.D.decode(a)
            return "cycle", self.run.where(src, line), list(b.values())
        if status == "instances":
            return ("instances",)
        cols = [np.concatenate([p[k] for p in parts]) if parts else np.zeros(0, np.int32) for k in range(3)]
        return ("ok", *cols, binary(b, np.float64).reshape(-1, 12))

    def arrays(self) -> tuple:
        kind, mat, xf, aux, ms, places, xc_ids, xc_blocks, surf = self.D.arrays()
        ints = [binary(x, np.int32) for x in (kind, mat, xf, aux)]
        return (*ints, binary(ms, np.float64), binary(places, np.float64), binary(xc_ids, np.int32),
                binary(xc_blocks, np.int32), binary(surf, np.int32))

    def unreached(self) -> tuple[int, NodeRef | None]:
        n, first = self.D.unreached()
        return n, (self.node(first) if first else None)
