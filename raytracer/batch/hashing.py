"""Content hashes: of the files a scene read (its script, Lua modules, meshes, and any
other asset found through the AssetCache) and of the settings that decide the pixels.
An output is up to date only when every one of these is unchanged."""
from __future__ import annotations

import hashlib
import json
from pathlib import Path

from raytracer.scene.assets import AssetCache


class RecordingAssetCache(AssetCache):
    """An AssetCache that remembers every file it found, in order, for hashing. It wraps
    `find`, which every asset lookup goes through, so new asset kinds are recorded too."""

    def __init__(self, search_path=None):
        super().__init__(search_path)
        self.found: list[Path] = []

    def find(self, name, scene_dirs, *args, **kwargs):
        path, looked = super().find(name, scene_dirs, *args, **kwargs)
        if path is not None and path not in self.found:
            self.found.append(path)
        return path, looked


# Digests by (resolved path, size, modification time): an animation reads the same meshes
# every frame, and hashing a large OBJ costs about as much as parsing it (75 MB: 0.1 s).
_DIGESTS: dict[tuple[str, int, int], str] = {}


def file_sha256(path: str | Path) -> str:
    p = Path(path)
    st = p.stat()
    key = (str(p.resolve()), st.st_size, st.st_mtime_ns)
    digest = _DIGESTS.get(key)
    if digest is None:
        h = hashlib.sha256()
        with open(p, "rb") as f:
            for block in iter(lambda: f.read(1 << 20), b""):
                h.update(block)
        digest = _DIGESTS[key] = h.hexdigest()
    return digest


def files_hash(digests: list[str]) -> str:
    """The scene hash: of the files' contents in the order they were read (names do not
    matter: a moved file with the same bytes renders the same image)."""
    return hashlib.sha256("\n".join(digests).encode()).hexdigest()


def settings_hash(settings: dict) -> str:
    return hashlib.sha256(json.dumps(settings, sort_keys=True, default=str).encode()).hexdigest()
