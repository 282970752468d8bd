"""Materials and lights as the gr API describes them (linear RGB).

Their fields, in order, and their defaults are the core's own (_core.Material and
_core.PointLight, ext/shading/material.h): the classes here are made from them, so a field
is added in C++ only. A Python Material holds texture objects where the core holds texture
indices; `material_table` turns a scene's materials into the core's records."""
from __future__ import annotations

import dataclasses
import functools
import itertools
import weakref

import numpy as np

from raytracer import _core

RGB = tuple[float, float, float]

# What a geometry node adds to its material (set_texture, set_bump, set_medium), never
# gr.material: the texture and bump are raytracer.textures.Texture objects here, the medium
# a Medium; indices in the core.
SURFACE_FIELDS = ("texture", "bump", "bump_strength", "medium")
TEXTURE_FIELDS = ("texture", "bump")


def _record_class(name: str, core, doc: str, python_defaults: dict, namespace: dict | None = None,
                  python_fields: dict | None = None):
    """A frozen dataclass with the fields of the core's record class `core`, in its order,
    with its defaults (except those python_defaults replaces), then python_fields (name:
    default), which only Python holds."""
    default = core()
    fields = [(f, object, dataclasses.field(default=python_defaults.get(f, getattr(default, f))))
              for f in core.fields]
    fields += [(f, object, dataclasses.field(default=v)) for f, v in (python_fields or {}).items()]
    cls = dataclasses.make_dataclass(name, fields, frozen=True, namespace={"__doc__": doc, **(namespace or {})})
    cls.__module__ = __name__   # pickled (Dask) by its place here
    return cls


Material = _record_class(
    "Material", _core.Material,
    "A surface: the classic Phong material plus mirror reflectivity (gr.material's 4th "
    "argument), the table form's fields, and what its node adds (texture, bump, "
    "bump_strength: see `surface_material`). The defaults are the table form's, "
    "gr.material{}; a geometry node with no material is drawn with DEFAULT_MATERIAL.",
    {f: None for f in (*TEXTURE_FIELDS, "medium")},
    {"emissive": property(lambda self: max(self.emission) > 0, doc="emits light: an area light")})

PointLight = _record_class(
    "PointLight", _core.PointLight,
    "Point light: intensity at distance d is colour / (c0 + c1 d + c2 d^2), falloff = (c0, c1, "
    "c2); a radius > 0 makes it a spherical light with soft shadows (gr.light's 4th argument), "
    "`samples` its shadow rays per lit point.", {})

class Density:
    """A medium's density grid (raytracer/scene/grids.py): float32 `values` (nz, ny, nx), x
    fastest. Compared by identity, so a Medium holding one stays hashable."""
    __slots__ = ("values", "__weakref__")

    def __init__(self, values: np.ndarray):
        self.values = values


Medium = _record_class(
    "Medium", _core.Medium,
    "A participating medium (gr.medium, media/medium.h): absorption and scattering "
    "coefficients per scene unit (linear RGB), the Henyey-Greenstein g, and `density`, a "
    "Density grid scaling both over its solid's box (media/grid.h), or None: homogeneous.", {},
    {"as_core": lambda self: _core.Medium(sigma_a=self.sigma_a, sigma_s=self.sigma_s, g=self.g)},
    {"density": None})

DEFAULT_MATERIAL = Material()


# One Material per distinct (material, texture, bump, strength) while any scene uses it:
# nodes sharing them share one row in the core, so the table stays as small as the scene's
# variety. Weak values: an entry (and the texture images its key holds) goes when the last
# flattened scene using it does, so a long-running process does not accumulate them.
_WITH_SURFACE: weakref.WeakValueDictionary[tuple, Material] = weakref.WeakValueDictionary()


def _with_surface(base: Material, texture, bump, bump_strength: float, medium=None) -> Material:
    key = (base, texture, bump, bump_strength, medium)
    m = _WITH_SURFACE.get(key)
    if m is None:
        m = dataclasses.replace(base, texture=texture, bump=bump, bump_strength=bump_strength, medium=medium)
        _WITH_SURFACE[key] = m
    return m


def surface_material(node, medium=None) -> Material:
    """The material a geometry node is drawn with: its own (or the default), with the
    node's texture and bump, and the medium inside it (`medium`, else the node's own)."""
    base = node.material or DEFAULT_MATERIAL
    texture, bump = getattr(node, "texture", None), getattr(node, "bump", None)
    medium = medium if medium is not None else getattr(node, "medium", None)
    if texture is None and bump is None and medium is None:
        return base
    return _with_surface(base, texture, bump, float(getattr(node, "bump_strength", 1.0)), medium)


@functools.cache
def _reader(core, names: tuple[str, ...]):
    """(read, width): read(x) is the tuple of the numbers of record x's fields `names`, a
    3-vector's three in a row; width its length. Made from the core's dtype, once: one flat
    tuple a record is the fastest way Python has to take 1e5 of them apart."""
    dtype = core.dtype
    source = "lambda r: (" + "".join(f"*r.{n}, " if dtype[n].shape else f"r.{n}, " for n in names) + ")"
    return eval(source), sum(dtype[n].shape[0] if dtype[n].shape else 1 for n in names)


def records(core, items: list, columns: dict | None = None) -> np.ndarray:
    """The core's records (an array of core.dtype, ext/bindings/records.h) of the Python
    records `items`; `columns` gives some fields' values instead of the items' attributes."""
    table = core.records(len(items))
    columns = columns or {}
    names = tuple(n for n in table.dtype.names if n not in columns)
    read, width = _reader(core, names)
    flat = np.fromiter(itertools.chain.from_iterable(map(read, items)), np.float64, count=len(items) * width)
    flat = flat.reshape(len(items), width)
    at = 0
    for name in names:
        k = table.dtype[name].shape[0] if table.dtype[name].shape else 1
        table[name] = flat[:, at:at + k].reshape(table[name].shape)
        at += k
    for name, values in columns.items():
        table[name] = values
    return table


def media_table(materials: list[Material], fog=None) -> tuple[list, np.ndarray, int]:
    """The distinct media of the materials' insides and the fog (each once, in the order
    first used), each material's index into them (-1: none) and the fog's (-1: none)."""
    media: list = []
    index: dict = {}

    def medium_id(m) -> int:
        if m is None:
            return -1
        if m not in index:
            index[m] = len(media)
            media.append(m)
        return index[m]

    ids = np.fromiter((medium_id(m.medium) for m in materials), np.int32, count=len(materials))
    return media, ids, medium_id(fog)


def material_table(materials: list[Material], medium_ids: np.ndarray | None = None) -> tuple[np.ndarray, list]:
    """The core's material records and the textures they index (each distinct texture once,
    in the order the materials first use them); medium_ids: each material's medium in the
    scene's media (media_table), by default as media_table numbers them without fog."""
    textures: list = []
    index: dict[int, int] = {}

    def tex_id(t) -> int:
        if t is None:
            return -1
        if id(t) not in index:
            index[id(t)] = len(textures)
            textures.append(t)
        return index[id(t)]

    ids = np.full((len(materials), len(TEXTURE_FIELDS)), -1, np.int32)
    for i, m in enumerate(materials):
        if m.texture is not None or m.bump is not None:
            ids[i] = [tex_id(getattr(m, f)) for f in TEXTURE_FIELDS]
    if medium_ids is None:
        medium_ids = media_table(materials)[1]
    columns = {f: ids[:, k] for k, f in enumerate(TEXTURE_FIELDS)}
    return records(_core.Material, materials, {**columns, "medium": medium_ids}), textures


def light_table(lights: list[PointLight]) -> np.ndarray:
    """The core's point-light records."""
    return records(_core.PointLight, lights)
