"""Finding and loading the files a scene names (OBJ meshes). Each distinct file is parsed
once per process, however many gr.mesh calls, renders or frames use it."""
from __future__ import annotations

import os
from contextlib import contextmanager
from pathlib import Path

from raytracer import _core, memory
from raytracer.errors import SceneError
from raytracer.scene.nodes import Where


def asset_search_path(extra: list[str] | None = None) -> list[Path]:
    """Directories searched after the scene's own and the current one: the CLI's
    --asset-path entries, then $RT_ASSET_PATH (os.pathsep-separated)."""
    dirs = [Path(p) for p in (extra or [])]
    dirs += [Path(p) for p in os.environ.get("RT_ASSET_PATH", "").split(os.pathsep) if p]
    return dirs


# Parsed meshes shared by every AssetCache of the process, keyed by resolved path, size and
# modification time (an edited file is parsed again). clear_mesh_cache() empties it.
_MESHES: dict[tuple[str, int, int], object] = {}
# Smoothed copies, keyed by the parsed mesh they were made from (kept alive beside it).
_SMOOTHED: dict[tuple[str, int], tuple[object, object]] = {}
# Files parsed with their polygons (for subdivision), keyed as _MESHES, and their limit
# surfaces by (that key, scheme, level).
_POLYGONS: dict[tuple[str, int, int], object] = {}
_SUBDIVIDED: dict[tuple, object] = {}
# What a subdivided triangle takes, all told: its share of the vertices and normals, its
# indices, Embree's BVH, and the refinement's working arrays (measured: 135 bytes at the
# peak, while the BVH of 1.5 million triangles was built; 103 once built).
SUBDIVIDED_TRIANGLE_BYTES = 160


def clear_mesh_cache() -> None:
    _MESHES.clear()
    _SMOOTHED.clear()
    _POLYGONS.clear()
    _SUBDIVIDED.clear()


def not_found(kind: str, name: str, looked: list[Path]) -> str:
    """The one-line reason a named asset was not found: every place looked (absolute, so
    the user sees which folder each relative name was tried in) and what to do: scenes
    that name their assets `Assets/x.obj` were written to be run from the folder above."""
    places = ", ".join(dict.fromkeys(str(Path(x).absolute()) for x in looked))
    return (f"cannot find {kind} '{name}' (looked for {places}); run rt from the folder the scene expects "
            f"its files in, or add that folder with --asset-path DIR")


class AssetCache:
    def __init__(self, search_path: list[Path] | None = None):
        self.search_path = list(search_path or [])

    def find(self, name: str, scene_dirs: list[Path], reads=None, fn: str = "gr.mesh",
             where: Where | None = None) -> tuple[Path | None, list[Path]]:
        """The file `name` refers to: next to the scene file that names it (and the main
        scene file), then the current directory, then the search path. Returns (path or
        None, the places looked in). With `reads` (access.Reads) only files inside the
        folders the scene may read are looked at; one outside raises its refusal."""
        p = Path(name)
        if p.is_absolute():
            cands = [p]
        else:
            cands, seen = [], set()
            for d in [*scene_dirs, Path.cwd(), *self.search_path]:
                real = d.resolve()
                if real not in seen:
                    seen.add(real)
                    cands.append(d / p)
        if reads is not None:
            return reads.first(fn, name, cands, where), cands
        for cand in cands:
            if cand.is_file():
                return cand, cands[:cands.index(cand) + 1]
        return None, cands

    def mesh(self, name: str, scene_dirs: list[Path], where: Where, smooth: bool = False, reads=None):
        """The parsed mesh; `smooth` gives faces without vn generated vertex normals (a
        separate cache entry: the same file may be used both ways)."""
        base = self._parsed(name, scene_dirs, where, reads)
        if not smooth:
            return base
        key = ("smooth", id(base))
        if key not in _SMOOTHED or _SMOOTHED[key][0] is not base:
            _SMOOTHED[key] = (base, base.with_smooth_normals())
        return _SMOOTHED[key][1]

    def subdivided(self, name: str, scene_dirs: list[Path], where: Where, scheme: str, level: int, reads=None):
        """The limit surface of the file's mesh by `scheme` at `level` (shapes/subdivision.h),
        made once per file, scheme and level; refused before the work when it would not fit
        in memory."""
        key, control = self._parsed(name, scene_dirs, where, reads, polygons=True)
        if (key, scheme, level) not in _SUBDIVIDED:
            with _obj_errors(where):
                triangles = control.subdivided_triangle_count(scheme, level)
                refused = memory.refusal(triangles * SUBDIVIDED_TRIANGLE_BYTES,
                                         f"gr.mesh: '{name}' subdivided at level {level} ({triangles:,} triangles)")
                if refused:
                    raise SceneError(f"{refused}; a lower level needs a quarter as much a level",
                                     where.path, where.line)
                _SUBDIVIDED[(key, scheme, level)] = control.subdivided(scheme, level)
        return _SUBDIVIDED[(key, scheme, level)]

    def _parsed(self, name: str, scene_dirs: list[Path], where: Where, reads=None, polygons: bool = False):
        """The parsed mesh (with polygons: (its cache key, the mesh parsed with its faces kept
        as polygons))."""
        path, looked = self.find(name, scene_dirs, reads, "gr.mesh", where)
        if path is None:
            raise SceneError(f"gr.mesh: {not_found('OBJ file', name, looked)}", where.path, where.line)
        st = path.stat()
        key = (str(path.resolve()), st.st_size, st.st_mtime_ns)
        cache = _POLYGONS if polygons else _MESHES
        if key not in cache:
            with _obj_errors(where):
                cache[key] = _core.Mesh.load(str(path), polygons=True) if polygons else _core.Mesh.load(str(path))
        return (key, cache[key]) if polygons else cache[key]


@contextmanager
def _obj_errors(where: Where):
    """An OBJ file's error as the file's line and the scene line that loaded it."""
    try:
        yield
    except _core.ObjError as e:
        obj_path, obj_line, message = e.args
        raise SceneError(f"{message} (OBJ file loaded by gr.mesh at {where.path}:{where.line})",
                         obj_path, obj_line) from None
    except RuntimeError as e:
        raise SceneError(f"gr.mesh: {e}", where.path, where.line) from None
