"""Textures: image files (mip-mapped in Python, looked up trilinearly in the core) and
procedural solid textures (evaluated in the core, ext/textures/)."""
from raytracer.textures.texture import KINDS, Texture

__all__ = ["KINDS", "Texture"]
