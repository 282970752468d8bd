"""The batch state file, `.rt-cache/batch-state.json` in the manifest's folder. For each
unit key: the files its scene read with their sha256, and the outputs with theirs. A unit
is up to date only if its entry exists, every file it read still has the recorded hash,
and every output exists with the recorded hash. The file is rewritten (atomically) after
each finished unit, so an interrupted batch resumes where it stopped."""
from __future__ import annotations

import json
import os
from pathlib import Path

from raytracer.batch.hashing import file_sha256

STATE_DIR = ".rt-cache"
STATE_FILE = "batch-state.json"


class BatchState:
    def __init__(self, folder: Path):
        self.path = Path(folder) / STATE_DIR / STATE_FILE
        self.units: dict[str, dict] = {}
        if self.path.is_file():
            try:
                self.units = json.loads(self.path.read_text(encoding="utf-8")).get("units", {})
            except (ValueError, AttributeError):
                self.units = {}   # a damaged state file only costs a re-render

    def up_to_date(self, key: str) -> dict | None:
        """The unit's entry when nothing it depends on changed, else None."""
        entry = self.units.get(key)
        if not entry:
            return None
        for f, sha in entry["deps"] + [(o["file"], o["sha256"]) for o in entry["outputs"]]:
            if not os.path.isfile(f) or file_sha256(f) != sha:
                return None
        return entry

    def record(self, key: str, deps: list[tuple[str, str]], outputs: list[dict]) -> None:
        for o in outputs:
            o["sha256"] = file_sha256(o["file"])
        # An entry that wrote one of these files is superseded (its settings changed).
        files = {o["file"] for o in outputs}
        for old in [k for k, u in self.units.items() if files & {o["file"] for o in u["outputs"]}]:
            del self.units[old]
        self.units[key] = {"deps": [list(d) for d in deps], "outputs": outputs}
        self.save()

    def save(self) -> None:
        self.path.parent.mkdir(parents=True, exist_ok=True)
        tmp = self.path.with_name(f".{self.path.name}.{os.getpid()}.tmp")
        tmp.write_text(json.dumps({"version": 1, "units": self.units}, indent=1, sort_keys=True), encoding="utf-8")
        os.replace(tmp, self.path)
