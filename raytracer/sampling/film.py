"""The film: a view of the per-pixel sums the core holds (`_core.Film`, ext/film/film.h).
The core splats every batch into them (`_core.Integrator.render`), each pixel's samples in
their fixed order, in float64, so the image does not depend on how the samples were batched,
traced or splatted, nor on the thread count.

Besides the filtered sums sum(w L), sum(w), each pixel keeps statistics of its own samples
(count, sum and sum of squares of their brightness) for adaptive sampling and the sample
count layer, and, when AOVs are asked for, sums of its primary hits' albedo, normal and
distance. A snapshot taken at the end of each pass is what image() and layers() resolve,
so an interrupted render shows whole passes only.
"""
from __future__ import annotations

import numpy as np

from raytracer import _core
from raytracer.sampling.filters import DEFAULT_FILTER, FilterSpec


class Film:
    """stats=False leaves out the per-pixel statistics (about a third of the splat's work)
    when every pixel takes the same samples: then each pixel's count is the passes' spp.
    beauty=True also keeps the box-filtered beauty (box_image), the denoiser's input, beside
    the image of the filter `spec`; with the box of radius 0.5 the two are one."""

    def __init__(self, width: int, y_begin: int, y_end: int, spec: FilterSpec, aovs: bool = False,
                 stats: bool = True, beauty: bool = False):
        self.width, self.y_begin, self.y_end, self.spec = width, y_begin, y_end, spec
        self.boxed = spec == DEFAULT_FILTER   # the filtered image is the box-filtered one
        self.core = _core.Film(width, y_begin, y_end, spec.kind, spec.radius, stats, aovs, beauty and not self.boxed)
        self.snap_passes = self.snap_spp = 0   # what the snapshot holds

    def snapshot(self, passes: int, spp: int) -> None:
        """Keep the sums as they are after `passes` passes (`spp` samples a pixel at most)."""
        self.core.snapshot()
        self.snap_passes, self.snap_spp = passes, spp

    def _rows(self, a: np.ndarray, y0: int, y1: int) -> np.ndarray:
        return a[y0 - self.y_begin:y1 - self.y_begin]

    def image(self, y0: int, y1: int) -> np.ndarray:
        """(y1 - y0, W, 3) float32 sum(w L) / sum(w) of the snapshot; 0 where no weight."""
        return self._resolve(self.core.snapshot_accum, y0, y1)

    def box_image(self, y0: int, y1: int) -> np.ndarray:
        """The box-filtered image of the snapshot (each pixel the mean of its own samples):
        image() with the box filter, else the beauty the film keeps beside it."""
        return self.image(y0, y1) if self.boxed else self._resolve(self.core.snapshot_beauty, y0, y1)

    def _resolve(self, sums: np.ndarray, y0: int, y1: int) -> np.ndarray:
        acc = self._rows(sums, y0, y1)
        w = acc[..., 3:4]
        with np.errstate(divide="ignore", invalid="ignore"):
            img = np.where(w > 0, acc[..., :3] / w, 0.0)
        paths = self.core.snapshot_light_paths
        if paths > 0:   # BDPT's light tracing: splats over the light subpaths traced
            img = img + self._rows(self.core.snapshot_splat, y0, y1) / paths
        return img.astype(np.float32)

    def layers(self, y0: int, y1: int) -> dict[str, np.ndarray]:
        """EXR layers of the snapshot: 'samples' (each pixel's own sample count) and, with
        AOVs, 'albedo' (mean kd), 'normal' (normalised mean shading normal, facing the
        camera) and 'depth' (mean distance along the ray) over the samples that hit
        something; a pixel no sample hit has zeros and an infinite depth."""
        stats = self.core.snapshot_stats
        if stats is not None:
            out = {"samples": self._rows(stats, y0, y1)[..., 0].astype(np.float32)}
        else:
            out = {"samples": np.full((y1 - y0, self.width), self.snap_spp, np.float32)}
        aov = self.core.snapshot_aov
        if aov is not None:
            a = self._rows(aov, y0, y1)
            hits = a[..., 7:8]
            with np.errstate(divide="ignore", invalid="ignore"):
                out["albedo"] = np.where(hits > 0, a[..., 0:3] / hits, 0.0).astype(np.float32)
                n = a[..., 3:6]
                length = np.linalg.norm(n, axis=-1, keepdims=True)
                out["normal"] = np.where(length > 0, n / length, 0.0).astype(np.float32)
                out["depth"] = np.where(hits[..., 0] > 0, a[..., 6] / hits[..., 0], np.inf).astype(np.float32)
        return out

    def unconverged(self, pixels: np.ndarray, threshold: float) -> np.ndarray:
        """The pixels (of `pixels`, global indices) whose own samples' brightness still has a
        standard error of the mean above threshold * max(mean, 0.02)."""
        local = pixels - np.uint32(self.y_begin * self.width)
        st = self.core.stats.reshape(-1, 3)[local]
        n, s1, s2 = st[:, 0], st[:, 1], st[:, 2]
        mean = s1 / n
        var = np.maximum(s2 - s1 * mean, 0.0) / np.maximum(n - 1, 1)
        err = np.sqrt(var / n)
        return pixels[err > threshold * np.maximum(mean, 0.02)]
