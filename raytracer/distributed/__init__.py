"""Rendering on Dask distributed workers: whole frames of a batch, or row bands (tiles) of
one image. Workers must see the scene files at the same absolute paths (a shared file
system, or the same checkout); each checks the scene hash the client computed, so a
worker with other files fails loudly instead of mixing images. See docs/distributed.md."""
from raytracer.distributed.frames import render_units
from raytracer.distributed.tiles import render_tiled, split_rows

__all__ = ["render_tiled", "render_units", "split_rows"]
