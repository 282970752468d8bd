"""Materials and lights as the gr API describes them (linear RGB)."""
from __future__ import annotations

from dataclasses import dataclass

RGB = tuple[float, float, float]


@dataclass(frozen=True)
class Material:
    """Classic Phong material plus mirror reflectivity (gr.material's 4th argument).

    The defaults are those of the table form `gr.material{}`; a geometry node with no
    material is drawn with `DEFAULT_MATERIAL`."""

    kd: RGB = (0.5, 0.5, 0.5)
    ks: RGB = (0.0, 0.0, 0.0)
    shininess: float = 1.0
    reflect: RGB = (0.0, 0.0, 0.0)

    def row(self) -> list[float]:
        """The layout the core reads: kd, ks, shininess, reflect."""
        return [*self.kd, *self.ks, self.shininess, *self.reflect]


DEFAULT_MATERIAL = Material()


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
