"""Geometry a script builds but never renders (issue 15, item 7): a node made with
gr.sphere, gr.mesh, gr.union, ... that no gr.render root reaches when that render is
called is not drawn, almost always because an add_child was forgotten. One warning line per
script run names how many there are and where the first was made; it is not an error."""
from __future__ import annotations

from raytracer.errors import warn_scene
from raytracer.scene.nodes import CsgNode, GeometryNode, Node


def mark_reached(root: Node, seen: set[int]) -> None:
    """Adds to `seen` the id() of every node under root: children, and CSG operands with
    their subtrees. A node reached twice (an instance) is walked once."""
    stack = [root]
    while stack:
        n = stack.pop()
        if id(n) in seen:
            continue
        seen.add(id(n))
        stack.extend(c for c, _ in n.children)
        if isinstance(n, CsgNode):
            stack.extend(n.operands)


def unreached(objects: list, seen: set[int]) -> list[GeometryNode]:
    """The geometry nodes among `objects` (in the order made) that no render reached. An
    operand of a CSG node is part of that node's solid, so only the CSG node counts."""
    operands = {id(o) for n in objects if isinstance(n, CsgNode) for o in n.operands}
    return [n for n in objects if isinstance(n, GeometryNode) and id(n) not in seen and id(n) not in operands]


def message(nodes: list[GeometryNode]) -> str:
    first = nodes[0]
    if len(nodes) == 1:
        return (f"the geometry node '{first.name}' made here is not drawn: no gr.render root reaches it "
                "(a missing add_child?)")
    return (f"{len(nodes)} geometry nodes are not drawn: no gr.render root reaches them (a missing "
            f"add_child?); the first, '{first.name}', is made here")


def warn_unreached(objects: list, seen: set[int]) -> None:
    nodes = unreached(objects, seen)
    if nodes:
        warn_scene(message(nodes), nodes[0].where.path, nodes[0].where.line)
