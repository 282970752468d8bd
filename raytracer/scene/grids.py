"""Scalar grids: the densities of heterogeneous media (gr.medium{density=...}, docs/media.md)
and the data of gr.volume (docs/volumes.md). Readers of `.npy`, NRRD (`.nrrd`, raw or
gzip encoding) and OpenVDB (`.vdb`, read by the core: ext/media/vdb_file.h) files and of
Lua tables `{nx, ny, nz, values...}`. Densities must be >= 0
(the default); a volume's values may be negative, as CT data are (nonnegative=False). Every reader gives a float32 array of shape (nz, ny, nx), x fastest, which is
what the core takes (media/grid.h); a bad file raises GridError with a one-line message.

Orders: a table's values and an NRRD file's data run x fastest (NRRD's first axis is its
fastest); an `.npy` array is indexed a[x, y, z] (shape (nx, ny, nz)), as numpy users write
a volume. A `.vdb` file's float or double grid gives its values over the bounding box of its
active voxels, x fastest (index x, then y, then z), as a table's."""
from __future__ import annotations

import gzip
import math
import re
from pathlib import Path

import numpy as np

from raytracer import _core

MAX_VALUES = 1 << 26   # samples a grid: 256 MB of float32
SUFFIXES = "(.npy, .nrrd, .vdb)"
# 'smoke.vdb#temperature': the grid of that name in the file (docs/media.md).
_VDB_GRID = re.compile(r"(.+\.vdb)#([^#]+)", re.IGNORECASE)

# NRRD's type names (NRRD0005 "type:" field) and their numpy kinds.
_NRRD_TYPES = {
    **dict.fromkeys(("signed char", "int8", "int8_t"), "i1"),
    **dict.fromkeys(("uchar", "unsigned char", "uint8", "uint8_t"), "u1"),
    **dict.fromkeys(("short", "short int", "signed short", "signed short int", "int16", "int16_t"), "i2"),
    **dict.fromkeys(("ushort", "unsigned short", "unsigned short int", "uint16", "uint16_t"), "u2"),
    **dict.fromkeys(("int", "signed int", "int32", "int32_t"), "i4"),
    **dict.fromkeys(("uint", "unsigned int", "uint32", "uint32_t"), "u4"),
    **dict.fromkeys(("longlong", "long long", "long long int", "signed long long", "signed long long int",
                     "int64", "int64_t"), "i8"),
    **dict.fromkeys(("ulonglong", "unsigned long long", "unsigned long long int", "uint64", "uint64_t"), "u8"),
    "float": "f4",
    "double": "f8",
}


class GridError(ValueError):
    """A density grid that cannot be used: the message is one line."""


def checked(values: np.ndarray, what: str, nonnegative: bool = True) -> np.ndarray:
    """values (nz, ny, nx) as float32, after checking the shape and that every value is a
    finite number (and >= 0 if `nonnegative`)."""
    if values.ndim != 3 or min(values.shape) < 1:
        raise GridError(f"{what}: a 3D grid expected, got shape {tuple(values.shape)}")
    if values.size > MAX_VALUES:
        raise GridError(f"{what}: at most {MAX_VALUES} values expected, got {values.size}")
    if not np.issubdtype(values.dtype, np.number) or np.issubdtype(values.dtype, np.complexfloating):
        raise GridError(f"{what}: numbers expected, got {values.dtype}")
    v = np.ascontiguousarray(values, dtype=np.float64)
    bad = ~np.isfinite(v) | (v < 0) if nonnegative else ~np.isfinite(v)
    if bad.any():
        z, y, x = (int(i) for i in np.argwhere(bad)[0])
        expected = "densities must be finite numbers >= 0" if nonnegative else "finite numbers expected"
        raise GridError(f"{what}: {expected}, got {v[z, y, x]:g} at x={x}, y={y}, z={z}")
    return np.ascontiguousarray(v, dtype=np.float32)


def from_table(items: list, what: str, nonnegative: bool = True) -> np.ndarray:
    """A grid from a table's list {nx, ny, nz, values...} (x fastest)."""
    if len(items) < 3:
        raise GridError(f"{what}: a table {{nx, ny, nz, values...}} expected, got {len(items)} numbers")
    dims = []
    for name, n in zip(("nx", "ny", "nz"), items[:3]):
        if isinstance(n, bool) or not isinstance(n, (int, float)) or n != int(n) or n < 1:
            raise GridError(f"{what}: {name} must be a whole number >= 1, got {n!r}")
        dims.append(int(n))
    nx, ny, nz = dims
    values = items[3:]
    if nx * ny * nz != len(values):
        raise GridError(f"{what}: {nx} x {ny} x {nz} = {nx * ny * nz} values expected, got {len(values)}")
    for i, v in enumerate(values):
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise GridError(f"{what}: value {i + 1} must be a number, got {type(v).__name__}")
    return checked(np.asarray(values, np.float64).reshape(nz, ny, nx), what, nonnegative)


def read_npy(path: Path, what: str, nonnegative: bool = True) -> np.ndarray:
    """A grid from an .npy file holding an array a[x, y, z] of shape (nx, ny, nz)."""
    try:
        a = np.load(path, allow_pickle=False)
    except (ValueError, OSError, EOFError) as e:
        raise GridError(f"{what}: '{path.name}' is not a readable .npy file ({str(e).splitlines()[0]})") from None
    if not isinstance(a, np.ndarray):
        raise GridError(f"{what}: '{path.name}' holds several arrays; one array (nx, ny, nz) expected")
    if a.ndim != 3:
        raise GridError(f"{what}: '{path.name}': an array of shape (nx, ny, nz) expected, got shape {a.shape}")
    return checked(np.transpose(a, (2, 1, 0)), f"{what} ('{path.name}')", nonnegative)


def read_nrrd(path: Path, what: str, nonnegative: bool = True) -> np.ndarray:
    """A grid from an NRRD file (attached data, raw or gzip encoding, 3 axes, x fastest)."""
    name = f"{what} ('{path.name}')"
    blob = path.read_bytes()
    if not blob.startswith(b"NRRD000"):
        raise GridError(f"{name}: not an NRRD file (no NRRD000x magic line)")
    end = blob.find(b"\n\n")
    if end < 0:
        raise GridError(f"{name}: the header has no end (a blank line before the data)")
    fields = {}
    for line in blob[:end].decode("latin-1").splitlines()[1:]:
        if line.startswith("#") or ":=" in line or not line.strip():
            continue   # comments and key/value pairs
        key, sep, val = line.partition(":")
        if not sep:
            raise GridError(f"{name}: header line '{line.strip()}' is not 'field: value'")
        fields[key.strip().lower()] = val.strip()
    for key in ("type", "dimension", "sizes", "encoding"):
        if key not in fields:
            raise GridError(f"{name}: the header has no '{key}:' field")
    if "data file" in fields or "datafile" in fields:
        raise GridError(f"{name}: detached data files are not supported (attach the data)")
    kind = _NRRD_TYPES.get(fields["type"].lower())
    if kind is None:
        raise GridError(f"{name}: type '{fields['type']}' is not supported (integers, float or double)")
    if fields["dimension"] != "3":
        raise GridError(f"{name}: 3 dimensions expected, got {fields['dimension']}")
    try:
        sizes = [int(s) for s in fields["sizes"].split()]
    except ValueError:
        raise GridError(f"{name}: sizes must be whole numbers, got '{fields['sizes']}'") from None
    if len(sizes) != 3 or min(sizes) < 1:
        raise GridError(f"{name}: three sizes >= 1 expected, got '{fields['sizes']}'")
    encoding = fields["encoding"].lower()
    data = blob[end + 2:]
    if encoding in ("gzip", "gz"):
        try:
            data = gzip.decompress(data)
        except (OSError, EOFError) as e:
            raise GridError(f"{name}: the gzip data cannot be read ({e})") from None
    elif encoding != "raw":
        raise GridError(f"{name}: encoding '{fields['encoding']}' is not supported (raw or gzip)")
    endian = ">" if fields.get("endian", "little").lower() == "big" else "<"
    dtype = np.dtype(endian + kind)
    count = math.prod(sizes)
    if count > MAX_VALUES:
        raise GridError(f"{name}: at most {MAX_VALUES} values expected, got {count}")
    if len(data) < count * dtype.itemsize:
        raise GridError(f"{name}: {count} values of {dtype.itemsize} bytes expected, got {len(data)} bytes")
    values = np.frombuffer(data, dtype, count=count, offset=len(data) - count * dtype.itemsize)
    nx, ny, nz = sizes
    return checked(values.reshape(nz, ny, nx), name, nonnegative)


def write_nrrd(path: Path, grid: np.ndarray, gzip_data: bool = True, kind: str = "float") -> None:
    """Writes a grid (nz, ny, nx) as an NRRD file of `kind` values, 'float' or 'uchar'
    (rounded and clipped to 0..255), for scripts and tests."""
    nz, ny, nx = grid.shape
    if kind == "uchar":
        data = np.clip(np.rint(grid), 0, 255).astype(np.uint8).tobytes()
    else:
        data = np.ascontiguousarray(grid, "<f4").tobytes()
    header = (f"NRRD0004\ntype: {kind}\ndimension: 3\nsizes: {nx} {ny} {nz}\nendian: little\n"
              f"encoding: {'gzip' if gzip_data else 'raw'}\n\n")
    Path(path).write_bytes(header.encode() + (gzip.compress(data, mtime=0) if gzip_data else data))


def split_name(text: str) -> tuple[str, str | None]:
    """A grid file's name as a scene gives it and the grid it names: 'smoke.vdb#heat' is
    ('smoke.vdb', 'heat'); any other text is (text, None)."""
    m = _VDB_GRID.fullmatch(text)
    return (m.group(1), m.group(2)) if m else (text, None)


def read_vdb(path: Path, what: str, nonnegative: bool = True, grid: str | None = None) -> np.ndarray:
    """A grid from an OpenVDB file: the float or double grid named `grid`, or without a name
    the one named 'density', else the file's first float or double grid; its values over
    the bounding box of its active voxels (inactive voxels there have the background)."""
    name = f"{what} ('{path.name}')"
    try:
        got = _core.read_vdb(str(path), grid or "", MAX_VALUES)
    except ValueError as e:
        raise GridError(f"{name}: {e}") from None
    return checked(got["values"], f"{what} ('{path.name}', grid '{got['name']}')", nonnegative)


def write_vdb(path: Path, grid: np.ndarray, voxel_size: float | tuple = 1.0, name: str = "density",
              inactive: np.ndarray | None = None) -> None:
    """Writes a grid (nz, ny, nx) as an OpenVDB file of one float grid `name` (a double grid
    for float64 values), with voxels of voxel_size (one number or x, y, z) from index
    (0, 0, 0); `inactive`, a boolean mask of the grid's shape, leaves those voxels inactive at
    the background 0 (a sparse grid), for scripts and tests."""
    values = np.ascontiguousarray(grid if np.asarray(grid).dtype == np.float64 else np.asarray(grid, np.float32))
    vs = (float(voxel_size),) * 3 if np.isscalar(voxel_size) else tuple(float(v) for v in voxel_size)
    mask = None if inactive is None else np.ascontiguousarray(inactive, np.uint8)
    _core.write_vdb(str(path), [(name, values, 0.0, mask)], vs)


def read_grid(path: Path, what: str, nonnegative: bool = True, grid: str | None = None) -> np.ndarray:
    """The grid in a file, by its suffix (`grid`: a .vdb file's grid by name)."""
    suffix = path.suffix.lower()
    if suffix == ".npy":
        return read_npy(path, what, nonnegative)
    if suffix == ".nrrd":
        return read_nrrd(path, what, nonnegative)
    if suffix == ".vdb":
        return read_vdb(path, what, nonnegative, grid)
    raise GridError(f"{what}: a grid file {SUFFIXES} expected, got '{path.name}'")
