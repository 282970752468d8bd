"""The older course API (gr-api.md, "The older course API"): gr.mesh(name, vertices, faces)
with the mesh inline, and the read-only io.open / io.lines that course helpers such as
readobj.lua use. older.lua does the Lua side; this is the Python side."""
from __future__ import annotations

import hashlib
from pathlib import Path

import numpy as np

from raytracer import _core
from raytracer.lua.values import Args, describe, is_table
from raytracer.scene.nodes import MESH, ShapeData, Where

OLDER_CALLS = ["mesh_inline"]
READ_MODES = (None, "r", "rb")
MAX_READ_BYTES = 1 << 30   # io.open reads the whole file at once; more is not a scene's helper file

MESH_OPTIONS = {"smooth": "generate smooth vertex normals for faces without vn"}
# Inline meshes by content: a scene that makes the same gr.mesh(name, verts, faces) in a loop
# gets one core mesh (one BVH), as an OBJ file named many times does.
_INLINE: dict[tuple[str, bool], object] = {}


class OlderCalls:
    """A mixin of GrBindings (lua/gr.py)."""

    def gr_mesh_inline(self, w: Where, name=None, vtext=None, ttext=None, options=None, at=None, expected=None,
                       value=None, given=None, *extra):
        a = Args(w, "gr.mesh")
        nm = a.string(name, "argument 1 (name)")
        if vtext is None:   # older.lua found a problem in the tables
            raise a.fail(f"{at}: {expected} expected, got {given or describe(value)}")
        smooth = mesh_options(a, options, "argument 4 (options)")
        key = (hashlib.sha256(f"{vtext}\n{ttext}".encode()).hexdigest(), smooth)
        mesh = _INLINE.get(key)
        if mesh is None:
            positions = np.fromstring(vtext, sep=" ").reshape(-1, 3)
            triangles = np.fromstring(ttext, dtype=np.int64, sep=" ").reshape(-1, 3)
            mesh = _core.Mesh.from_arrays(positions, triangles, f"{w.path}:{w.line} (gr.mesh '{nm}')")
            if smooth:
                mesh = mesh.with_smooth_normals()
            _INLINE[key] = mesh
        return nm, self._new(ShapeData(MESH, mesh=mesh))


def mesh_options(a: Args, options, what: str) -> bool:
    """gr.mesh's options table (both forms): whether to smooth."""
    if options is None:
        return False
    if is_table(options) and any(options[k] is not None for k in ("subdivide", "level")):
        raise a.fail(f"{what}: subdivide and level expected only for a mesh read from an OBJ file "
                     "(gr.mesh(name, 'file.obj', {subdivide = ...})), got them for one given as tables")
    f = a.fields(options, MESH_OPTIONS, what)
    if "smooth" in f and not isinstance(f["smooth"], bool):
        raise a.fail(f"options.smooth: true or false expected, got {describe(f['smooth'])}")
    return f.get("smooth", False)


def read_file(run, w: Where, fn: str, name=None, mode=None) -> bytes | tuple[None, str]:
    """io.open / io.lines: the bytes of a file found in the folder of the Lua file calling,
    the scene's folder or the asset search path, if the scene may read it (raytracer/access.py),
    or (None, message) when there is no such file (io.open then returns nil, message)."""
    a = Args(w, fn)
    if not isinstance(name, str):
        raise a.fail(f"argument 1 (file name): string expected, got {describe(name)}")
    if mode not in READ_MODES:
        shown = f"'{mode}'" if isinstance(mode, str) else describe(mode)
        raise a.fail(f"argument 2 (mode): 'r' or 'rb' expected (scene scripts can only read files), got {shown}")
    p = Path(name)
    shown = name if len(name) <= 80 else name[:77] + "..."
    bases = [None] if p.is_absolute() else [run.dir_of(w), run.scene_dir, *run.assets.search_path]
    cands = list(dict.fromkeys(p if base is None else base / p for base in bases))
    for cand in cands:
        try:   # names no file can have fail here, wherever they point (nothing is read)
            cand.resolve().is_file()
        except (OSError, RuntimeError, ValueError) as e:   # too long, a symlink loop, a NUL in the name
            why = {RuntimeError: "a loop of symbolic links", ValueError: "a NUL character in the name"}
            return None, f"{shown}: cannot be opened ({why.get(type(e)) or e.strerror or e})"
    # Refused by where the name points, found or not: a script cannot probe other folders.
    found = run.reads.first(fn, name, cands, w)
    if found is None:
        looked = ", ".join(dict.fromkeys(str(c.parent) for c in cands))
        return None, f"{shown}: No such file in the folders a scene may read (looked in {looked})"
    try:
        real = found.resolve()
        size = real.stat().st_size
        if size > MAX_READ_BYTES:
            raise a.fail(f"'{shown}' is {size >> 20} MiB; a scene may read files of at most {MAX_READ_BYTES >> 30} GiB")
        data = real.read_bytes()
    except OSError as e:
        return None, f"{shown}: cannot be opened ({e.strerror or e})"
    run.assets.find(str(real), [])   # recorded as a file the scene read (rt batch hashes it)
    return data
