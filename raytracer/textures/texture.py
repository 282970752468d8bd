"""The texture object of the gr API and the dict the core reads (ext/bindings/convert.cpp
texture_from). A texture is a value: once made it never changes, and one texture may be
given to any number of nodes."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from raytracer import _core

RGB = tuple[float, float, float]

KINDS = _core.TextureKind.__members__   # name -> the core's TextureKind (ext/textures/texture.h)


@dataclass(eq=False)
class Texture:
    kind: str                                  # a key of KINDS
    scale: tuple[float, float, float] = (1.0, 1.0, 1.0)
    offset: tuple[float, float, float] = (0.0, 0.0, 0.0)
    a: RGB = (0.0, 0.0, 0.0)                   # procedural: the two colours blended
    b: RGB = (1.0, 1.0, 1.0)
    octaves: int = 4
    frequency: float = 1.0                     # marble stripes / wood rings per unit
    turbulence: float = 1.0
    levels: list[np.ndarray] = field(default_factory=list)   # image: mip pyramid, float32 (H, W, 3)
    normal_map: bool = False
    world_space: bool = False                  # solid textures: space = 'world'
    path: str = ""                             # image: the file it came from

    def as_core(self) -> dict:
        return {"kind": KINDS[self.kind], "scale": list(self.scale), "offset": list(self.offset),
                "a": list(self.a), "b": list(self.b), "octaves": int(self.octaves),
                "frequency": float(self.frequency), "turbulence": float(self.turbulence),
                "normal_map": bool(self.normal_map),
                "world_space": bool(self.world_space), "levels": self.levels}
