"""OpenVDB grids (issue 17 item 4): gr.medium{density = 'file.vdb'} and gr.volume(name,
'file.vdb', ...), read by the core (ext/media/vdb_file.{h,cpp}, _core.read_vdb) and checked
by raytracer/scene/grids.py like every other grid (docs/media.md, "OpenVDB files").

The files are written here by OpenVDB itself (_core.write_vdb, _core.testing.write_vdb_box),
so what a test expects is what it wrote: the values it gave at the voxels it made active,
the background at the others, the voxel size and index offset it set. A grid read from a
.vdb is the same array as the one given as .npy, so the two render the same bits."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from test_media import SLAB, render
from test_media_grids import SMOKE

from raytracer import _core
from raytracer.api import load
from raytracer.errors import SceneError
from raytracer.scene import grids

ROOT = Path(__file__).resolve().parents[1]


def read(path, grid=""):
    return _core.read_vdb(str(path), grid, grids.MAX_VALUES)


# --- what is read back -------------------------------------------------------------------------

def test_values_read_back_are_the_array_written(tmp_path):
    rng = np.random.default_rng(17)
    a = rng.uniform(0.01, 5, size=(3, 4, 5)).astype(np.float32)      # (nz, ny, nx), all active
    _core.write_vdb(str(tmp_path / "g.vdb"), [("density", a)], voxel_size=(0.5, 0.25, 2.0), first=(5, -3, 2))
    got = read(tmp_path / "g.vdb")
    assert got["values"].dtype == np.float32 and np.array_equal(got["values"], a)
    assert (got["name"], got["type"], got["first"], got["background"]) == ("density", "float", (5, -3, 2), 0.0)
    assert got["voxel_size"] == (0.5, 0.25, 2.0)
    # The linear transform the writer set: world = diag(voxel size) * index.
    assert np.array_equal(got["index_to_world"], np.diag([0.5, 0.25, 2.0, 1.0]))
    # Through the scene's reader: the same float32 array.
    assert np.array_equal(grids.read_grid(tmp_path / "g.vdb", "density"), a)


def test_the_order_of_a_vdb_grid_is_the_npy_files(tmp_path):
    # Index x, y, z of the VDB grid is a[x, y, z] of the .npy file: both read as (nz, ny, nx).
    xyz = np.arange(1, 2 * 3 * 4 + 1, dtype=np.float32).reshape(2, 3, 4)   # a[x, y, z], nx=2, ny=3, nz=4
    np.save(tmp_path / "g.npy", xyz)
    grids.write_vdb(tmp_path / "g.vdb", np.transpose(xyz, (2, 1, 0)))
    from_vdb = grids.read_grid(tmp_path / "g.vdb", "density")
    assert from_vdb.shape == (4, 3, 2)
    assert np.array_equal(from_vdb, grids.read_grid(tmp_path / "g.npy", "density"))
    assert from_vdb[3, 2, 1] == xyz[1, 2, 3]


def test_a_double_grid_keeps_its_doubles(tmp_path):
    a = np.array([[[1 + 2.0 ** -40, 2.5], [1e-300, 7.0]]])              # not all float32 numbers
    _core.write_vdb(str(tmp_path / "d.vdb"), [("density", a)])
    got = read(tmp_path / "d.vdb")
    assert got["type"] == "double" and got["values"].dtype == np.float64
    assert np.array_equal(got["values"], a)
    # The scene's grid is float32, as from a float64 .npy.
    assert np.array_equal(grids.read_grid(tmp_path / "d.vdb", "density"), a.astype(np.float32))


def test_inactive_voxels_read_as_the_background(tmp_path):
    rng = np.random.default_rng(5)
    a = rng.uniform(1, 2, size=(4, 5, 6)).astype(np.float32)
    inactive = rng.uniform(size=a.shape) < 0.4
    for corner in [(0, 0, 0), (-1, -1, -1)]:
        inactive[corner] = False          # the active box stays the whole array
    for background in (0.0, 0.25):
        _core.write_vdb(str(tmp_path / "s.vdb"), [("density", a, background, inactive)])
        got = read(tmp_path / "s.vdb")
        assert got["background"] == background
        assert np.array_equal(got["values"], np.where(inactive, np.float32(background), a))


def test_the_active_voxels_bounding_box_is_the_grid(tmp_path):
    # Active voxels only in the middle of the array: the grid read is their box.
    a = np.zeros((6, 7, 8), np.float32)
    inactive = np.ones(a.shape, bool)
    inactive[1:4, 2:6, 3:5] = False
    a[1:4, 2:6, 3:5] = np.arange(3 * 4 * 2).reshape(3, 4, 2) + 1
    _core.write_vdb(str(tmp_path / "b.vdb"), [("density", a, 0.0, inactive)], first=(10, 20, 30))
    got = read(tmp_path / "b.vdb")
    assert got["first"] == (13, 22, 31)                                   # index of the box's first voxel
    assert np.array_equal(got["values"], a[1:4, 2:6, 3:5])


def test_tiles_and_pruned_leaves_read_as_their_voxels(tmp_path):
    # A 16 x 8 x 8 grid whose first 8^3 leaf is one value: the writer prunes it into a tile.
    # A sparse fill of a box bigger than a leaf is tiles and partial leaves.
    a = np.full((8, 8, 16), 3.0, np.float32)
    a[:, :, 8:] = np.random.default_rng(2).uniform(0, 1, size=(8, 8, 8))
    _core.write_vdb(str(tmp_path / "t.vdb"), [("density", a)])
    assert np.array_equal(read(tmp_path / "t.vdb")["values"], a)
    _core.testing.write_vdb_box(str(tmp_path / "f.vdb"), "density", (-3, 0, 5), (40, 20, 41), 1.5)
    got = read(tmp_path / "f.vdb")
    assert got["first"] == (-3, 0, 5) and got["values"].shape == (37, 21, 44)
    assert np.all(got["values"] == 1.5)


def test_which_grid_is_read(tmp_path):
    shape = (2, 2, 2)
    ones, twos, threes = (np.full(shape, v, np.float32) for v in (1, 2, 3))
    vel = np.zeros(shape + (3,), np.float32)
    # Without a name: the grid named 'density', wherever it is in the file...
    _core.write_vdb(str(tmp_path / "a.vdb"), [("flame", ones), ("density", twos), ("heat", threes)])
    assert read(tmp_path / "a.vdb")["name"] == "density"
    assert np.all(read(tmp_path / "a.vdb")["values"] == 2)
    # ... else the file's first float or double grid (int32 and vec3s grids left out).
    _core.write_vdb(str(tmp_path / "b.vdb"), [("vel", vel), ("smoke", threes), ("mask", ones.astype(np.int32)),
                                              ("heat", twos.astype(np.float64))])
    assert read(tmp_path / "b.vdb")["name"] == "smoke"
    _core.write_vdb(str(tmp_path / "b.vdb"), [("vel", vel), ("heat", twos.astype(np.float64)), ("smoke", threes)])
    assert read(tmp_path / "b.vdb")["name"] == "heat" and read(tmp_path / "b.vdb")["type"] == "double"
    # By name, and a second grid of the same name as name[1].
    assert np.all(read(tmp_path / "a.vdb", "heat")["values"] == 3)
    _core.write_vdb(str(tmp_path / "c.vdb"), [("density", ones), ("density", threes)])
    assert np.all(read(tmp_path / "c.vdb", "density[1]")["values"] == 3)
    assert np.all(read(tmp_path / "c.vdb")["values"] == 1)


def test_a_grid_file_names_its_grid_after_a_hash():
    assert grids.split_name("smoke.vdb#heat") == ("smoke.vdb", "heat")
    assert grids.split_name("dir/Smoke.VDB#density[1]") == ("dir/Smoke.VDB", "density[1]")
    assert grids.split_name("smoke.vdb") == ("smoke.vdb", None)
    assert grids.split_name("a#b.npy") == ("a#b.npy", None)     # only a .vdb file's name has a grid part


def test_the_bundled_smoke_vdb_is_the_smoke_nrrd(tmp_path):
    # scenes/grids/make_smoke.py writes both: the .vdb keeps the voxels of density > 0 active,
    # so it is the NRRD's grid over their bounding box (one voxel less along x and z).
    nrrd = grids.read_grid(ROOT / "scenes/grids/smoke.nrrd", "density")
    got = read(ROOT / "scenes/grids/smoke.vdb")
    nz = np.argwhere(nrrd > 0)
    lo, hi = nz.min(axis=0), nz.max(axis=0) + 1
    assert got["first"] == tuple(int(v) for v in lo[::-1])
    assert np.array_equal(got["values"], nrrd[lo[0]:hi[0], lo[1]:hi[1], lo[2]:hi[2]])


# --- rendered: a .vdb grid is the same grid as its .npy ---------------------------------------

@pytest.mark.parametrize("integrator", ["path", "whitted"])
def test_a_vdb_medium_renders_the_bits_of_the_same_npy(write, tmp_path, integrator):
    rng = np.random.default_rng(8)
    xyz = rng.uniform(0, 3, size=(5, 6, 4))                      # a[x, y, z] float64, as numpy users write
    np.save(tmp_path / "g.npy", xyz)
    grids.write_vdb(tmp_path / "g.vdb", np.transpose(xyz, (2, 1, 0)).astype(np.float32))
    images = []
    for name in ("g.npy", "g.vdb", "g.vdb#density"):
        lua = SMOKE.replace("INTEGRATOR", integrator).replace(
            "density = {2, 3, 2, 0, 1, 2, 3, 1, 0, 3, 2, 1, 1, 0.5, 2}", f"density = '{name}'")
        assert f"density = '{name}'" in lua
        images.append(render(write, lua, name="s.lua", threads=2))
    assert images[0].mean() > 0.01
    assert np.array_equal(images[0], images[1]) and np.array_equal(images[0], images[2])


def test_a_named_grid_is_the_one_rendered(write, tmp_path):
    # Two grids of the slab's ramp, 0 to 2 and 0 to 4 along z: through the slab of depth d,
    # exp(-sigma d) and exp(-2 sigma d) (the mean density 1 and 2).
    ramp = np.array([0.0, 2.0], np.float32).reshape(2, 1, 1)
    _core.write_vdb(str(tmp_path / "r.vdb"), [("density", ramp), ("thick", 2 * ramp)])
    d, sigma = 1.3, 0.7
    for name, depth in (("r.vdb", 1), ("r.vdb#thick", 2)):
        img = render(write, SLAB.format(d=d, medium=f"sigma_a = {sigma}, density = '{name}'", integrator="whitted",
                                        spp=1), name="w.lua")
        assert np.allclose(img, np.exp(-sigma * d * depth), rtol=5e-4), name


VOLUME = """
local v = gr.volume('v', '{grid}', {{transfer = {{{{0, 0, 0, 0, 0}}, {{1, 1, 0.5, 0.2, 3}}}}}})
v:translate(-0.5, -0.5, -0.5)
v:rotate('y', 30)
gr.render(v, 'v.png', 16, 16, {{0, 0, 3}}, {{0, 0, -1}}, {{0, 1, 0}}, 40, {{0, 0, 0}}, {{}},
          {{integrator = 'whitted', spp = 1, background = {{0.2, 0.2, 0.3}}}})
"""


def test_a_vdb_volume_renders_the_bits_of_the_same_npy(write, tmp_path):
    # gr.volume's values may be negative (CT data): the reader keeps them.
    xyz = np.random.default_rng(4).uniform(-0.5, 1, size=(6, 5, 4))
    np.save(tmp_path / "v.npy", xyz)
    grids.write_vdb(tmp_path / "v.vdb", np.transpose(xyz, (2, 1, 0)).astype(np.float32), inactive=None)
    npy, vdb = (render(write, VOLUME.format(grid=g), name="v.lua") for g in ("v.npy", "v.vdb"))
    assert npy.std() > 0.01 and np.array_equal(npy, vdb)


# --- errors: one line at the call ---------------------------------------------------------------

def _files(tmp_path: Path) -> None:
    ones = np.ones((2, 2, 2), np.float32)
    (tmp_path / "junk.vdb").write_bytes(b"not a vdb file at all")
    _core.write_vdb(str(tmp_path / "g.vdb"), [("density", ones), ("vel", np.zeros((2, 2, 2, 3), np.float32))])
    cut = (tmp_path / "g.vdb").read_bytes()
    (tmp_path / "cut.vdb").write_bytes(cut[:len(cut) // 3])
    _core.write_vdb(str(tmp_path / "ints.vdb"), [("mask", ones.astype(np.int32)),
                                                 ("vel", np.zeros((2, 2, 2, 3), np.float32))])
    _core.write_vdb(str(tmp_path / "none.vdb"), [])
    _core.write_vdb(str(tmp_path / "empty.vdb"), [("density", ones, 0.0, np.ones((2, 2, 2), bool))])
    _core.write_vdb(str(tmp_path / "neg.vdb"), [("density", np.array([[[1, -2]]], np.float32))])
    # 2048^3 voxels active (tiles only, a small file): refused before 34 GB of float32 are made.
    _core.testing.write_vdb_box(str(tmp_path / "big.vdb"), "density", (-1024, -1024, -1024), (1023, 1023, 1023), 1)


BAD = [
    ("'nothere.vdb'", "density: cannot find grid file 'nothere.vdb' (looked for "),
    ("'nothere.vdb#heat'", "density: cannot find grid file 'nothere.vdb' (looked for "),
    ("'junk.vdb'", "density ('junk.vdb'): not an OpenVDB file (no VDB magic number)"),
    ("'cut.vdb'", "density ('cut.vdb'): cannot be read as OpenVDB: it ends too soon (cut short or damaged)"),
    ("'none.vdb'", "density ('none.vdb'): holds no grids"),
    ("'ints.vdb'", "density ('ints.vdb'): no float or double grid (its grids: mask (int32), vel (vec3s))"),
    ("'g.vdb#heat'", "density ('g.vdb'): no grid named 'heat' (its grids: density (float), vel (vec3s))"),
    ("'g.vdb#vel'", "density ('g.vdb'): grid 'vel' holds vec3s values; a float or double grid expected"),
    ("'empty.vdb'", "density ('empty.vdb'): grid 'density' has no active voxels"),
    ("'neg.vdb'", "density ('neg.vdb', grid 'density'): densities must be finite numbers >= 0, got -2 at x=1, "
                  "y=0, z=0"),
    ("'big.vdb'", "density ('big.vdb'): grid 'density': at most 67108864 values expected, got 2048 x 2048 x 2048 "
                  "(its active voxels' bounding box)"),
]


@pytest.mark.parametrize("value, message", BAD, ids=[v for v, _ in BAD])
def test_bad_vdb_files_are_one_line_errors(write, tmp_path, value, message):
    _files(tmp_path)
    p = write("bad.lua", f"local x = 1\ngr.medium{{sigma_a = 1, density = {value}}}\n")
    with pytest.raises(SceneError) as e:
        load(p)
    text = str(e.value)
    assert text.startswith(f"{p}:2: gr.medium: ") and message in text and "\n" not in text, text
    assert e.value.line == 2


def test_bad_vdb_volumes_are_one_line_errors(write, tmp_path):
    _files(tmp_path)
    for grid, message in [("'g.vdb#heat'", "argument 2 (grid) ('g.vdb'): no grid named 'heat'"),
                          ("'junk.vdb'", "argument 2 (grid) ('junk.vdb'): not an OpenVDB file")]:
        p = write("badv.lua", f"-- a volume\nlocal v = gr.volume('v', {grid}, {{transfer = {{{{0, 1, 1, 1, 1}}}}}})\n")
        with pytest.raises(SceneError) as e:
            load(p)
        assert str(e.value).startswith(f"{p}:2: gr.volume: ") and message in str(e.value), str(e.value)
        assert "\n" not in str(e.value)


def test_a_bad_vdb_from_the_command_line_is_one_line_and_exit_2(write, tmp_path):
    import subprocess
    import sys
    _files(tmp_path)
    path = write("cli.lua", "gr.medium{density = 'g.vdb#heat'}\n")
    run = subprocess.run([sys.executable, "-m", "raytracer", str(path)], capture_output=True, text=True,
                         cwd=tmp_path)
    assert run.returncode == 2
    assert run.stderr.strip() == (f"{path}:1: gr.medium: density ('g.vdb'): no grid named 'heat' (its grids: "
                                  f"density (float), vel (vec3s))")
