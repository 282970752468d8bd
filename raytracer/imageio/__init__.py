"""Writing images: PNG (8-bit, tone-mapped) and EXR (float32 linear RGB)."""
from raytracer.imageio.write import write_image

__all__ = ["write_image"]
