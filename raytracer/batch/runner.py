"""Running a manifest: expand jobs into units (frames), skip the up-to-date ones, render the
rest here or on Dask workers, write each image with its provenance, record it in the state
file as soon as it is written (so an interrupted batch resumes), and sum up for the report."""
from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path

from raytracer import memory
from raytracer.access import Access
from raytracer.batch.manifest import Manifest
from raytracer.batch.state import BatchState
from raytracer.batch.units import UnitResult, UnitSpec, render_unit
from raytracer.distributed import render_units
from raytracer.driver import RenderSettings
from raytracer.errors import RtError
from raytracer.imageio.write import write_image


@dataclass
class OutputRecord:
    """One image of the batch, rendered now or skipped as up to date (for the report)."""
    job: str
    file: str
    status: str          # 'rendered' or 'up to date'
    seconds: float       # render time (recorded when it was rendered)
    size: str
    spp: int
    reference: str | None = None


@dataclass
class BatchSummary:
    outputs: list[OutputRecord] = field(default_factory=list)
    rendered_units: int = 0
    skipped_units: int = 0
    seconds: float = 0.0


# Bytes a batch keeps for each of its units (frames) while it plans and runs them: the unit,
# its place in the pending list, its state entry and its report row (measured: 340 for the
# unit alone). 10^8 frames would need about 200 GiB: refused before the list is made.
UNIT_BYTES = 2048


def expand(manifest: Manifest, threads: int = 0, access: Access | None = None) -> list[UnitSpec]:
    """The units of a manifest. Its scenes may read and write in the manifest's folder too
    (as in their own: the script's output names are taken from there), and a job's output is
    written wherever it points (the manifest's author named it, as with rt -o)."""
    access = (access or Access.make(by="rt batch")).widened([manifest.folder], [manifest.folder])
    count = sum(len(job.frames or [1]) for job in manifest.jobs)
    refused = memory.refusal(count * UNIT_BYTES, f"a batch of {count} frames")
    if refused:
        raise RtError(refused, str(manifest.path))
    units = []
    for job in manifest.jobs:
        w, h = job.size or (None, None)
        r = dict(job.render)
        lens = {k: r.pop(k) for k in ("aperture", "focal_distance", "fov") if k in r}
        if "lens" in r:
            lens["type"] = r.pop("lens")
        settings = RenderSettings(width=w, height=h, spp=job.spp, seed=job.seed, max_depth=job.max_depth,
                                  background=job.background, threads=threads, lens=lens or None, **r)
        frames = job.frames or [1]
        for frame in frames:
            units.append(UnitSpec(job=job.name, scene=str(job.scene.resolve()), frame=frame, frames=len(frames),
                                  fps=job.fps, animated=job.frames is not None, bounds=job.bounds,
                                  asset_path=tuple(job.asset_path), settings=settings, output=job.output,
                                  reference=job.reference, base_dir=str(manifest.folder.resolve()),
                                  access=access))
    return units


def _write(result: UnitResult, state: BatchState, summary: BatchSummary, say) -> None:
    outputs = []
    for img in result.images:
        Path(img.name).parent.mkdir(parents=True, exist_ok=True)
        meta = dict(img.metadata, **{"rt.job_key": result.spec.key})
        write_image(img.name, img.image, layers=img.layers, metadata=meta, **img.tone)
        outputs.append({"file": img.name, "seconds": img.seconds, "size": f"{img.width}x{img.height}",
                        "spp": img.spp, "reference": img.reference})
        summary.outputs.append(OutputRecord(result.spec.job, img.name, "rendered", img.seconds,
                                            f"{img.width}x{img.height}", img.spp, img.reference))
        say(f"{img.name}: {img.width}x{img.height}, {img.spp} spp, {img.seconds:.2f} s")
    state.record(result.spec.key, result.deps, outputs)
    summary.rendered_units += 1


def run_batch(manifest: Manifest, *, force: bool = False, scheduler=None, tiles: int | None = None,
              threads: int = 0, say=print, allow_read: list[str] | None = None,
              allow_write: list[str] | None = None) -> BatchSummary:
    """Render every unit of `manifest` that is not up to date (all of them with force).
    allow_read, allow_write: more folders its scenes may read and write (rt batch
    --allow-read, --allow-write; docs/batch.md)."""
    access = Access.make(allow_read, allow_write, by="rt batch")
    t0 = time.perf_counter()
    state = BatchState(manifest.folder)
    summary = BatchSummary()
    pending = []
    for spec in expand(manifest, threads, access):
        entry = None if force else state.up_to_date(spec.key)
        if entry is None:
            pending.append(spec)
            continue
        summary.skipped_units += 1
        for o in entry["outputs"]:
            summary.outputs.append(OutputRecord(spec.job, o["file"], "up to date", o["seconds"], o["size"],
                                                o["spp"], o.get("reference")))
            say(f"{o['file']}: up to date")
    if pending and scheduler is not None:
        for result in render_units(pending, scheduler, tiles=tiles):
            _write(result, state, summary, say)
    else:
        if tiles:
            raise RtError("--tiles needs --scheduler (tiles are spread over Dask workers)")
        for spec in pending:
            _write(render_unit(spec), state, summary, say)
    summary.seconds = time.perf_counter() - t0
    return summary
