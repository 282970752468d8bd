"""Every bundled scene, rendered small, against the sha256 of its float32 pixels stored in
tests/refs/image_hashes.json: a refactor that changes any image by a single bit is seen here.

The stored hashes were made at the commit that made the build portable (x86-64-v2, no float
contraction, Embree pinned to SSE4.2), after comparing each image with the one rendered
before that change (the largest difference 0.025 in one edge pixel of two_views.lua's second
view, all others below 6e-5) and looking at them. The build is the same bits on any x86-64
machine, so these hold everywhere. When an image is meant to change, re-make the file with
`python3 -m pytest tests/test_image_hashes.py --update-refs`, look at the images, and say
in the commit which scenes changed and why.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import numpy as np
import pytest

import raytracer
from raytracer.regress import golden

ROOT = Path(__file__).resolve().parents[1]
REFS = Path(__file__).resolve().parent / "refs" / "image_hashes.json"
# Every scene rt ships; scenes/lib/ holds the modules scenes `require` (no gr.render of their own).
SCENES = sorted(p.relative_to(ROOT).as_posix() for p in (ROOT / "scenes").rglob("*.lua")
                if "lib" not in p.relative_to(ROOT / "scenes").parts[:-1])
SIZE, SPP = (64, 48), 4
# Scenes rendered again under an integrator they do not ask for, so that its images are
# watched too: radiosity on a box lit by an emitter, a classic scene of point lights and a
# fine mesh (the vase, in clusters).
OTHER = {"radiosity": ["scenes/cornell.lua", "scenes/hierarchy.lua", "scenes/textures.lua"]}


def scene_hashes(path: str, integrator: str | None = None) -> dict[str, str]:
    loaded = raytracer.load(ROOT / path)
    out = {}
    for i in range(len(loaded)):
        kw = {"integrator": integrator} if integrator else {}
        img = np.ascontiguousarray(raytracer.render(loaded, index=i, size=SIZE, spp=SPP, **kw), dtype=np.float32)
        out[f"{path}#{i}" + (f" {integrator}" if integrator else "")] = hashlib.sha256(img.tobytes()).hexdigest()
    return out


@pytest.mark.slow
def test_every_bundled_scene_renders_the_stored_bits():
    got = {}
    for path in SCENES:
        got.update(scene_hashes(path))
    for integrator, paths in OTHER.items():
        for path in paths:
            got.update(scene_hashes(path, integrator))
    if golden.UPDATE_REFS or not REFS.exists():
        REFS.write_text(json.dumps(got, indent=1, sort_keys=True) + "\n")
        pytest.skip(f"wrote {REFS.name} ({len(got)} images): look at them and commit it")
    stored = json.loads(REFS.read_text())
    changed = sorted(k for k in got if stored.get(k) != got[k])
    missing = sorted(set(stored) - set(got))
    assert not changed and not missing, f"images changed: {changed}; no longer rendered: {missing}"
