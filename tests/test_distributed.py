"""Dask: tiles of one image and frames of a batch on a LocalCluster (2 worker processes,
loopback) give the same pixels, bit for bit, as a local render; a worker killed in the
middle of a job costs nothing: every tile comes back exactly once."""
from __future__ import annotations

import os
import signal
import time
from pathlib import Path

import numpy as np
import pytest

import raytracer
from raytracer.distributed import split_rows

pytest.importorskip("distributed")

ROOT = Path(__file__).resolve().parent.parent
DEMO = ROOT / "scenes" / "demo.lua"


@pytest.fixture(scope="module")
def client():
    from distributed import Client, LocalCluster
    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                           dashboard_address=None, silence_logs=50)
    c = Client(cluster)
    yield c
    c.close()
    cluster.close()


def test_split_rows_covers_every_row_once():
    for height, tiles in [(1, 4), (7, 3), (100, 7), (2048, 16), (5, 5)]:
        bands = split_rows(height, tiles)
        rows = np.concatenate([np.arange(a, b) for a, b in bands])
        assert np.array_equal(rows, np.arange(height)) and len(bands) == min(height, tiles)


@pytest.mark.slow
def test_tiles_are_bit_identical_to_a_local_render(client):
    local = raytracer.render(DEMO, size=(64, 48), spp=4, seed=2)
    for tiles in (1, 3, 7):
        remote = raytracer.render(DEMO, size=(64, 48), spp=4, seed=2, scheduler=client, tiles=tiles)
        assert remote.dtype == local.dtype and np.array_equal(remote, local)


@pytest.mark.slow
def test_denoised_tiles_are_denoised_once_assembled_as_a_local_render_is(client):
    cornell = ROOT / "scenes" / "cornell.lua"
    local = raytracer.render(cornell, size=(24, 20), spp=4, denoise=True)
    for tiles in (1, 3):
        remote = raytracer.render(cornell, size=(24, 20), spp=4, denoise=True, scheduler=client, tiles=tiles)
        assert np.array_equal(remote, local), tiles


@pytest.mark.slow
def test_npr_tiles_get_their_lines_and_strokes_once_assembled_as_a_local_render_does(client):
    scene = ROOT / "scenes" / "npr.lua"
    local = raytracer.render(scene, size=(64, 40))
    for tiles in (1, 3):
        assert np.array_equal(raytracer.render(scene, size=(64, 40), scheduler=client, tiles=tiles), local), tiles


def test_scheduler_address_and_provenance(client, tmp_path):
    from PIL import Image
    out = tmp_path / "t.png"
    img = raytracer.render(DEMO, size=(32, 24), scheduler=client.scheduler.address, tiles=4, output=out)
    assert np.array_equal(img, raytracer.render(DEMO, size=(32, 24)))
    with Image.open(out) as im:
        assert im.text["rt.tiles"] == "4"


def test_batch_frames_on_workers_match_a_local_batch(client, tmp_path):
    from PIL import Image

    from raytracer.batch.manifest import load_manifest
    from raytracer.batch.runner import run_batch
    spin = ROOT / "scenes" / "animation" / "spin.lua"
    for name, kw in (("local", {}), ("dask", {"scheduler": client}), ("tiles", {"scheduler": client, "tiles": 3})):
        folder = tmp_path / name
        folder.mkdir()
        (folder / "jobs.toml").write_text(f'[[job]]\nscene = "{spin}"\nframes = "1-4"\nsize = "40x30"\n'
                                          f'spp = 2\noutput = "out/f_%d.png"\n')
        summary = run_batch(load_manifest(folder / "jobs.toml"), say=lambda _: None, **kw)
        assert summary.rendered_units == 4
    for f in range(1, 5):
        a, b, c = (np.asarray(Image.open(tmp_path / n / "out" / f"f_{f}.png")) for n in ("local", "dask", "tiles"))
        assert np.array_equal(a, b) and np.array_equal(a, c)
    again = run_batch(load_manifest(tmp_path / "dask" / "jobs.toml"), scheduler=client, say=lambda _: None)
    assert again.rendered_units == 0 and again.skipped_units == 4


class WorkerKiller:
    """Kills one worker process (SIGKILL) from a thread, once `total` tasks whose keys start
    with `prefix` are known to the scheduler, at least one is finished and the worker with
    the most of them still has some running: a failure in the middle of a job."""

    def __init__(self, client, prefix: str, total: int):
        import threading
        self.client, self.prefix, self.total = client, prefix, total
        self.pids = client.run(os.getpid)   # worker address -> process id
        self.seen: dict = {}
        self.error: Exception | None = None
        self.finished = threading.Event()
        self.thread = threading.Thread(target=self._run)

    def _states(self):
        prefix = self.prefix
        return self.client.run_on_scheduler(
            lambda dask_scheduler: [ts.state for k, ts in dask_scheduler.tasks.items() if str(k).startswith(prefix)])

    def _run(self):
        try:
            self._watch()
        except Exception as e:  # noqa: BLE001  (kept for the test to report)
            self.error = e

    def _watch(self):
        deadline = time.time() + 60
        while time.time() < deadline and not self.finished.is_set():
            states = self._states()
            processing = self.client.processing()
            victim = max(processing, key=lambda w: len(processing[w]), default=None)
            if len(states) == self.total and "memory" in states and victim and processing[victim]:
                if victim not in self.pids:   # a worker the nanny restarted since
                    self.pids = self.client.run(os.getpid)
                try:
                    os.kill(self.pids[victim], signal.SIGKILL)
                except (KeyError, ProcessLookupError):   # one that died before the scheduler noticed
                    self.pids = self.client.run(os.getpid)
                    continue
                self.seen.update(done=states.count("memory"), running=len(processing[victim]))
                return
            time.sleep(0.005)

    def __enter__(self):
        self.thread.start()
        return self

    def __exit__(self, *exc):
        self.finished.set()
        self.thread.join()

    def killed_mid_job(self) -> bool:
        assert self.error is None, f"the killer thread failed: {self.error!r}"
        return bool(self.seen) and 0 < self.seen["done"] < self.total and self.seen["running"] > 0


@pytest.mark.slow
def test_a_worker_killed_mid_job_loses_and_duplicates_nothing(client):
    """render_tiled in the main thread while one worker process is killed with tiles still
    running. The scheduler re-runs the dead worker's tiles on the other one (the nanny
    restarts the dead one); render_tiled takes each band once (it checks every row is
    covered exactly once) and the image is identical to a local render."""
    from raytracer.distributed.tiles import render_tiled
    from raytracer.driver import RenderSettings
    scene = raytracer.load(DEMO)
    settings = RenderSettings(width=96, height=96, spp=64, seed=1)   # about 0.1 s a tile: time to act
    with WorkerKiller(client, "rt-tile-", 24) as killer:
        result, n = render_tiled(scene, 0, settings, client, tiles=24)
    assert killer.killed_mid_job(), killer.seen
    local = raytracer.render(DEMO, size=(96, 96), spp=64, seed=1)
    assert n == 24 and result.complete and np.array_equal(result.image, local)
    # The cluster goes on rendering (the nanny restarts the dead worker meanwhile).
    assert np.array_equal(raytracer.render(DEMO, size=(96, 96), spp=64, seed=1, scheduler=client, tiles=4), local)


@pytest.mark.slow
def test_a_worker_killed_mid_batch_loses_and_duplicates_nothing(client, tmp_path):
    """The same for the frames of a batch: every frame written once, identical to a local
    render of it, recorded once in the state file."""
    import json

    from PIL import Image

    from raytracer.batch.manifest import load_manifest
    from raytracer.batch.runner import run_batch
    spin = ROOT / "scenes" / "animation" / "spin.lua"
    (tmp_path / "jobs.toml").write_text(f'[[job]]\nscene = "{spin}"\nframes = "1-12"\nsize = "96x72"\n'
                                        f'spp = 64\noutput = "out/f_%02d.png"\n')
    written = []
    with WorkerKiller(client, "rt-frame-", 12) as killer:
        summary = run_batch(load_manifest(tmp_path / "jobs.toml"), scheduler=client, say=written.append)
    assert killer.killed_mid_job(), killer.seen
    assert summary.rendered_units == 12 and len(written) == 12
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == [f"f_{f:02d}.png" for f in range(1, 13)]
    state = json.loads((tmp_path / ".rt-cache" / "batch-state.json").read_text())
    assert len(state["units"]) == 12
    for f in (1, 6, 12):
        png = np.asarray(Image.open(tmp_path / "out" / f"f_{f:02d}.png").convert("RGB"), dtype=np.int32)
        img = raytracer.render(spin, size=(96, 72), spp=64, frame=f, frames=12)
        assert np.array_equal(png, np.floor(np.clip(img, 0, 1) * 255 + 0.5).astype(np.int32))


def test_a_worker_that_sees_other_files_refuses(client, tmp_path, write):
    from raytracer.errors import RtError
    scene_file = write("s.lua", 'gr.render(gr.sphere("s"), "s.png", 8, 8, {0,0,5}, {0,0,-1}, {0,1,0}, 40, '
                                '{0.2,0.2,0.2}, {})\n')
    scene = raytracer.load(scene_file)
    scene_file.write_text(scene_file.read_text() + "-- edited after loading\n")
    with pytest.raises(RtError, match="the files this worker .* reads differ from the client's"):
        raytracer.render(scene, scheduler=client, tiles=2)


@pytest.mark.slow
def test_rt_batch_scheduler_flag(client, tmp_path, run_rt):
    """The command line: `rt batch JOBS.toml --scheduler ADDRESS [--tiles N]` against the
    test cluster's address, pixels equal to a local batch of the same manifest."""
    from PIL import Image
    manifest = tmp_path / "jobs.toml"
    manifest.write_text(f'[[job]]\nscene = "{DEMO}"\nsize = "48x36"\noutput = "out/d.png"\n\n'
                        f'[[job]]\nscene = "{DEMO}"\nsize = "48x36"\nspp = 2\noutput = "out/d2.png"\n')
    address = client.scheduler.address
    proc = run_rt("batch", manifest, "--scheduler", address, "--tiles", "3", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.splitlines()[-1].startswith("rt batch: 2 rendered")
    for name, spp in (("d.png", None), ("d2.png", 2)):
        png = np.asarray(Image.open(tmp_path / "out" / name).convert("RGB"), dtype=np.int32)
        kw = {"spp": spp} if spp else {}
        img = raytracer.render(DEMO, size=(48, 36), **kw)
        assert np.array_equal(png, np.floor(np.clip(img, 0, 1) * 255 + 0.5).astype(np.int32))
        with Image.open(tmp_path / "out" / name) as im:
            assert im.text["rt.tiles"] == "3"
    proc = run_rt("batch", manifest, "--tiles", "3", cwd=tmp_path)
    assert proc.returncode == 2 and proc.stderr.strip() == "rt: --tiles needs --scheduler (tiles are spread over Dask workers)"


@pytest.mark.parametrize("address", ["nonsense", "127.0.0.1:x", "tcp://host"])
def test_a_malformed_scheduler_address_is_a_one_line_error(tmp_path, run_rt, address):
    manifest = tmp_path / "jobs.toml"
    manifest.write_text(f'[[job]]\nscene = "{DEMO}"\nsize = "8x8"\noutput = "o.png"\n')
    proc = run_rt("batch", manifest, "--scheduler", address, cwd=tmp_path)
    assert proc.returncode == 2
    assert proc.stderr == f"rt: --scheduler: an address like tcp://host:8786 expected, got '{address}'\n"


@pytest.mark.slow
def test_a_scene_error_on_a_worker_reaches_the_command_line(client, tmp_path, run_rt):
    """A frame whose script fails on a worker: the batch stops with the script's own
    one-line `file:line: message`, exit 2."""
    scene = tmp_path / "bad.lua"
    scene.write_text("if frame == 2 then gr.sphere(5) end\n"
                     "gr.render(gr.sphere('s'), 'b.png', 8, 8, {0,0,5}, {0,0,-1}, {0,1,0}, 40, {0.2,0.2,0.2}, {})\n")
    manifest = tmp_path / "jobs.toml"
    manifest.write_text('[[job]]\nscene = "bad.lua"\nframes = "1-3"\noutput = "out/b_%d.png"\n')
    proc = run_rt("batch", manifest, "--scheduler", client.scheduler.address, cwd=tmp_path)
    assert proc.returncode == 2, proc.stderr
    assert proc.stderr.strip().splitlines()[-1].startswith(f"{scene}:1: gr.sphere: argument 1 (name): string expected")
