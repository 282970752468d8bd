"""Geometry a script builds but never renders (issue 15, item 7): a node made with
gr.sphere, gr.mesh, gr.union, ... that no gr.render root reaches when that render is
called is not drawn, almost always because an add_child was forgotten. One warning line per
script run names how many there are and where the first was made; it is not an error.

The store's walk (ext/bindings/lua_walk.cpp) marks what each render reaches (CSG operands and their subtrees too); an
operand of a CSG node is part of that node's solid, so only the CSG node counts."""
from __future__ import annotations

from raytracer.errors import warn_scene


def message(count: int, first) -> str:
    if count == 1:
        return (f"the geometry node '{first.name}' made here is not drawn: no gr.render root reaches it "
                "(a missing add_child?)")
    return (f"{count} geometry nodes are not drawn: no gr.render root reaches them (a missing "
            f"add_child?); the first, '{first.name}', is made here")


def warn_unreached(dag) -> None:
    count, first = dag.unreached()
    if count:
        warn_scene(message(count, first), first.where.path, first.where.line)
