"""Materials and lights as the gr API describes them (linear RGB)."""
from __future__ import annotations

import weakref
from dataclasses import dataclass, replace

import numpy as np

RGB = tuple[float, float, float]


@dataclass(frozen=True)
class Material:
    """Classic Phong material plus mirror reflectivity (gr.material's 4th argument) and the
    table form's dielectric fields. `texture`, `bump` and `bump_strength` come from the
    node (set_texture, set_bump), never from gr.material: see `surface_material`.

    The defaults are those of the table form `gr.material{}`; a geometry node with no
    material is drawn with `DEFAULT_MATERIAL`."""

    kd: RGB = (0.5, 0.5, 0.5)
    ks: RGB = (0.0, 0.0, 0.0)
    shininess: float = 1.0
    reflect: RGB = (0.0, 0.0, 0.0)
    transmit: RGB = (0.0, 0.0, 0.0)      # weight of the smooth dielectric interface
    ior: float = 1.5                     # index of refraction of the inside
    absorption: RGB = (0.0, 0.0, 0.0)    # Beer-Lambert coefficient, per scene unit
    texture: object = None               # raytracer.textures.Texture modulating kd
    bump: object = None                  # Texture: height map or normal map
    bump_strength: float = 1.0
    emission: RGB = (0.0, 0.0, 0.0)      # radiance from the front side: an area light
    roughness: float = 0.0               # > 0: glossy reflection and transmission (GGX, alpha = r^2)
    light_samples: int = 16              # shadow rays per lit point to each emitter of this material
    glossy_samples: int = 16             # glossy rays per first-bounce hit (deeper bounces: 1)

    @property
    def emissive(self) -> bool:
        return max(self.emission) > 0

    def row(self, texture_index: int = -1, bump_index: int = -1) -> list[float]:
        """The layout the core reads (ext/shading/material.h): kd, ks, shininess, reflect,
        transmit, ior, absorption, texture index, bump index, bump strength, emission,
        roughness, light samples, glossy samples."""
        return [*self.kd, *self.ks, self.shininess, *self.reflect, *self.transmit, self.ior, *self.absorption,
                texture_index, bump_index, self.bump_strength, *self.emission, self.roughness,
                float(self.light_samples), float(self.glossy_samples)]


DEFAULT_MATERIAL = Material()
MATERIAL_ROW_FIELDS = len(DEFAULT_MATERIAL.row())


# One Material per distinct (material, texture, bump, strength) while any scene uses it:
# nodes sharing them share one row in the core, so the table stays as small as the scene's
# variety. Weak values: an entry (and the texture images its key holds) goes when the last
# flattened scene using it does, so a long-running process does not accumulate them.
_WITH_SURFACE: weakref.WeakValueDictionary[tuple, Material] = weakref.WeakValueDictionary()


def _with_surface(base: Material, texture, bump, bump_strength: float) -> Material:
    key = (base, texture, bump, bump_strength)
    m = _WITH_SURFACE.get(key)
    if m is None:
        m = replace(base, texture=texture, bump=bump, bump_strength=bump_strength)
        _WITH_SURFACE[key] = m
    return m


def surface_material(node) -> Material:
    """The material a geometry node is drawn with: its own (or the default), with the
    node's texture and bump."""
    base = node.material or DEFAULT_MATERIAL
    texture, bump = getattr(node, "texture", None), getattr(node, "bump", None)
    if texture is None and bump is None:
        return base
    return _with_surface(base, texture, bump, float(getattr(node, "bump_strength", 1.0)))


def material_table(materials: list[Material]) -> tuple[np.ndarray, list]:
    """The core's material rows and the textures they index (each distinct texture once)."""
    textures: list = []
    index: dict[int, int] = {}

    def tex_id(t) -> int:
        if t is None:
            return -1
        if id(t) not in index:
            index[id(t)] = len(textures)
            textures.append(t)
        return index[id(t)]

    rows = [m.row(tex_id(m.texture), tex_id(m.bump)) for m in materials]
    return np.array(rows, dtype=np.float64).reshape(-1, MATERIAL_ROW_FIELDS), textures


@dataclass(frozen=True)
class PointLight:
    """Point light: intensity at distance d is colour / (c0 + c1 d + c2 d^2)."""

    position: tuple[float, float, float]
    colour: RGB
    falloff: tuple[float, float, float] = (1.0, 0.0, 0.0)
    radius: float = 0.0   # > 0: a spherical light with soft shadows (gr.light's 4th argument)
    samples: int = 1      # its shadow rays per lit point

    def row(self) -> list[float]:
        """The layout the core reads: position, colour, falloff, radius, samples."""
        return [*self.position, *self.colour, *self.falloff, self.radius, float(self.samples)]
