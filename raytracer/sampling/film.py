"""The film: per-pixel sums the samples are splatted into (the splat itself is the core's
_core.film_add, ext/film/film.cpp: one thread, samples in order, float64 sums, so the image
does not depend on how the samples were batched or traced).

Besides the filtered sums sum(w L), sum(w), each pixel keeps statistics of its own samples
(count, sum and sum of squares of their brightness) for adaptive sampling and the sample
count layer, and, when AOVs are asked for, sums of its primary hits' albedo, normal and
distance. A snapshot taken at the end of each pass is what image() and layers() resolve,
so an interrupted render shows whole passes only.
"""
from __future__ import annotations

import numpy as np

from raytracer import _core
from raytracer.sampling.filters import FilterSpec


class Film:
    """stats=False leaves out the per-pixel statistics (about a third of the splat's work)
    when every pixel takes the same samples: then each pixel's count is the passes' spp."""

    def __init__(self, width: int, y_begin: int, y_end: int, spec: FilterSpec, aovs: bool = False,
                 stats: bool = True):
        self.width, self.y_begin, self.y_end, self.spec = width, y_begin, y_end, spec
        rows = y_end - y_begin
        self.accum = np.zeros((rows, width, 4))
        self.stats = np.zeros((rows, width, 3)) if stats else None
        self.aov = np.zeros((rows, width, 8)) if aovs else None
        self._snap = {k: np.zeros_like(a) for k, a in self._live().items()}
        self.snap_passes = self.snap_spp = 0   # what the snapshot holds

    def _live(self) -> dict[str, np.ndarray]:
        return {k: a for k, a in (("accum", self.accum), ("stats", self.stats), ("aov", self.aov))
                if a is not None}

    def add(self, film: np.ndarray, radiance: np.ndarray, aov: np.ndarray | None = None) -> None:
        _core.film_add(self.spec.kind, self.spec.radius, film, radiance, aov, self.width, self.y_begin,
                       self.y_end, self.accum, self.stats, self.aov if aov is not None else None)

    def snapshot(self, passes: int, spp: int) -> None:
        """Keep the sums as they are after `passes` passes (`spp` samples a pixel at most)."""
        for k, src in self._live().items():
            np.copyto(self._snap[k], src)
        self.snap_passes, self.snap_spp = passes, spp

    def _rows(self, a: np.ndarray, y0: int, y1: int) -> np.ndarray:
        return a[y0 - self.y_begin:y1 - self.y_begin]

    def image(self, y0: int, y1: int) -> np.ndarray:
        """(y1 - y0, W, 3) float32 sum(w L) / sum(w) of the snapshot; 0 where no weight."""
        acc = self._rows(self._snap["accum"], y0, y1)
        w = acc[..., 3:4]
        with np.errstate(divide="ignore", invalid="ignore"):
            img = np.where(w > 0, acc[..., :3] / w, 0.0)
        return img.astype(np.float32)

    def layers(self, y0: int, y1: int) -> dict[str, np.ndarray]:
        """EXR layers of the snapshot: 'samples' (each pixel's own sample count) and, with
        AOVs, 'albedo' (mean kd), 'normal' (normalised mean shading normal, facing the
        camera) and 'depth' (mean distance along the ray) over the samples that hit
        something; a pixel no sample hit has zeros and an infinite depth."""
        if self.stats is not None:
            out = {"samples": self._rows(self._snap["stats"], y0, y1)[..., 0].astype(np.float32)}
        else:
            out = {"samples": np.full((y1 - y0, self.width), self.snap_spp, np.float32)}
        if self.aov is not None:
            a = self._rows(self._snap["aov"], y0, y1)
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
        st = self.stats.reshape(-1, 3)[local]
        n, s1, s2 = st[:, 0], st[:, 1], st[:, 2]
        mean = s1 / n
        var = np.maximum(s2 - s1 * mean, 0.0) / np.maximum(n - 1, 1)
        err = np.sqrt(var / n)
        return pixels[err > threshold * np.maximum(mean, 0.02)]
