"""scenes/cornell.lua, Mitsuba 3's built-in Cornell box (docs/cornell.md).

(a) The geometry: the scene is flattened as rt renders it, and every shape's world corners,
    its facing (the rectangles' normals, the boxes' handedness), material and the camera are
    compared with what Mitsuba itself reported: ../shared/reference-scenes/cornell_box.json
    (the team's shared data beside the checkout, as CI has it; written by `cornell.py dump`
    from mi.cornell_box() in Mitsuba 3.9.1). Nothing expected here comes from rt.
(b) A small render of it with the path tracer against a stored high-spp reference
    (tests/refs/cornell_64x64_4096spp.png; how and why it is trusted: tests/refs/README.md).
"""
from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from raytracer import _core

ROOT = Path(__file__).resolve().parent.parent
SCENE = ROOT / "scenes" / "cornell.lua"
MITSUBA_JSON = ROOT.parent / "shared" / "reference-scenes" / "cornell_box.json"
MITSUBA = json.loads(MITSUBA_JSON.read_text()) if MITSUBA_JSON.exists() else None
needs_mitsuba_dump = pytest.mark.skipif(MITSUBA is None, reason=f"{MITSUBA_JSON} (the shared data) is not beside the checkout")
REFS = Path(__file__).resolve().parent / "refs"

# gr's canonical shapes (docs/gr-api.md): the rectangle x, z in [-1, 1] at y = 0, normal +y,
# and the unit cube [0, 1]^3.
GR_RECTANGLE = np.array([[-1, 0, -1], [1, 0, -1], [1, 0, 1], [-1, 0, 1]], dtype=float)
GR_CUBE = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], dtype=float)
KIND_RECTANGLE, KIND_BOX = _core.ShapeKind.rectangle, _core.ShapeKind.box
TOL = 2e-6                             # the JSON's corners are rounded to 6 decimals


@pytest.fixture(scope="module")
def job():
    from raytracer.api import load
    jobs = load(SCENE)
    assert len(jobs) == 1
    return jobs[0]


def world(points: np.ndarray, m: np.ndarray) -> np.ndarray:
    return points @ m[:, :3].T + m[:, 3]


def same_point_set(a: np.ndarray, b: np.ndarray) -> bool:
    """Every point of a has one of b within TOL, and the other way round."""
    d = np.linalg.norm(a[:, None, :] - b[None, :, :], axis=2)
    return len(a) == len(b) and bool((d.min(axis=1) < TOL).all() and (d.min(axis=0) < TOL).all())


def mitsuba_normal(corners: np.ndarray) -> np.ndarray:
    """A Mitsuba rectangle's world normal from its corners, listed in the order of the
    canonical (-1,-1), (1,-1), (1,1), (-1,1) of the z = 0 square with normal +z."""
    n = np.cross(corners[1] - corners[0], corners[3] - corners[0])
    return n / np.linalg.norm(n)


def match_shapes(job):
    """For each of Mitsuba's shapes, the index of the rt shape with the same world corners."""
    flat = job.flat
    found = {}
    for name, s in MITSUBA["shapes"].items():
        want = np.array(s["world_corners"])
        kind, canon = (KIND_RECTANGLE, GR_RECTANGLE) if s["type"] == "rectangle" else (KIND_BOX, GR_CUBE)
        hits = [i for i in range(len(flat.shape_kinds))
                if flat.shape_kinds[i] == kind and same_point_set(world(canon, flat.shape_matrices[i]), want)]
        assert len(hits) == 1, f"{name}: {len(hits)} rt shapes have Mitsuba's world corners {want.tolist()}"
        found[name] = hits[0]
    return found


@needs_mitsuba_dump
def test_every_shape_has_mitsubas_world_corners(job):
    found = match_shapes(job)
    assert len(job.flat.shape_kinds) == len(MITSUBA["shapes"]) == 8
    assert sorted(found.values()) == list(range(8))          # one to one, nothing extra
    assert not job.flat.mesh_groups and not job.flat.csg_groups


@needs_mitsuba_dump
def test_rectangles_face_the_way_mitsubas_do(job):
    """The normal decides which side a one-sided emitter lights and which side a wall faces."""
    for name, i in match_shapes(job).items():
        s = MITSUBA["shapes"][name]
        m = job.flat.shape_matrices[i]
        if s["type"] == "rectangle":
            n = np.linalg.inv(m[:, :3]).T @ np.array([0.0, 1.0, 0.0])   # gr.rectangle's +y normal
            n /= np.linalg.norm(n)
            np.testing.assert_allclose(n, mitsuba_normal(np.array(s["world_corners"])), atol=1e-6,
                                       err_msg=name)
        else:   # a box: outward stays outward when the matrix keeps handedness
            assert np.linalg.det(m[:, :3]) > 0, name


@needs_mitsuba_dump
def test_materials_and_the_emitter(job):
    mats = job.flat.materials
    for name, i in match_shapes(job).items():
        s = MITSUBA["shapes"][name]
        mat = mats[job.flat.shape_materials[i]]
        np.testing.assert_allclose(mat.kd, MITSUBA["bsdfs"][s["bsdf"]]["reflectance_rgb"], rtol=1e-6, err_msg=name)
        emission = s["emitter"]["radiance_rgb"] if "emitter" in s else [0, 0, 0]
        np.testing.assert_allclose(mat.emission, emission, rtol=1e-6, err_msg=name)
        assert tuple(mat.ks) == (0, 0, 0) and tuple(mat.reflect) == (0, 0, 0) and tuple(mat.transmit) == (0, 0, 0)


@needs_mitsuba_dump
def test_camera_and_options(job):
    cam = MITSUBA["camera"]
    look = cam["equivalent_look_at"]
    # Mitsuba's camera-to-world: column 2 is the viewing direction, column 1 up, column 0
    # the image's LEFT (Mitsuba convention), so rt's right = view x up must be minus column 0.
    c2w = np.array(cam["to_world"])
    view = np.array(job.view) / np.linalg.norm(job.view)
    np.testing.assert_allclose(job.eye, look["origin"], atol=1e-6)
    np.testing.assert_allclose(job.eye, c2w[:3, 3], atol=1e-6)
    np.testing.assert_allclose(view, c2w[:3, 2], atol=1e-6)
    np.testing.assert_allclose(job.up, c2w[:3, 1], atol=1e-6)
    np.testing.assert_allclose(np.cross(view, job.up), -c2w[:3, 0], atol=1e-6)
    assert cam["fov_axis"] == "smaller" and job.width == job.height     # so fov is the vertical one
    assert job.fovy == pytest.approx(cam["fov_deg"])
    assert (job.width, job.height) == (cam["film"]["width"], cam["film"]["height"]) == (512, 512)
    assert job.lights == [] and tuple(job.ambient) == (0, 0, 0)
    o = job.options
    assert o["integrator"] == "path" and o["max_depth"] == MITSUBA["integrator"]["max_depth"] == 8
    assert not np.any(np.asarray(o["background"], dtype=float))        # black (as top and bottom)
    # Mitsuba's Gaussian has stddev 0.5 (cut at radius 2); rt's gaussian is s = radius / 3
    assert o["filter"].name == "gaussian" and o["filter"].radius / 3 == pytest.approx(0.5)


# -- (b) a small render against rt's own converged one ---------------------------------
SMALL = "64x64"
CONVERGED = REFS / "cornell_64x64_4096spp.png"
# Mean FLIP of the 64-spp render against the 4096-spp one: 0.036-0.037 for seeds 0-4; the
# small box turned the wrong way scores 0.067, the light 10% too bright 0.11 (tests/refs/README.md).
SMALL_FLIP = 0.045


def rt_png(out: Path, *flags) -> Path:
    cmd = [sys.executable, "-m", "raytracer", str(SCENE), "--size", SMALL, "-o", str(out), "--quiet", *flags]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, f"{' '.join(cmd)} exited {proc.returncode}:\n{proc.stderr}"
    return out


@pytest.mark.slow
def test_small_cornell_matches_its_converged_reference(tmp_path):
    """64x64 at the scene's 64 spp against the same view at 4096 spp. The reference is not
    rewritten by `pytest --update-refs` (compare, not assert_image_matches): a 64-spp image
    must never become it. Why it is trusted: tests/refs/README.md."""
    from raytracer.regress import compare
    flip = compare(CONVERGED, rt_png(tmp_path / "cornell.png")).flip
    assert flip < SMALL_FLIP, f"mean FLIP {flip:.4f} against {CONVERGED.name}"


@pytest.mark.slow
def test_small_cornell_threshold_sees_missing_indirect_light(tmp_path):
    """Direct light only (max_depth 2: no colour bleeding, black ceiling) is far outside it."""
    from raytracer.regress import compare
    flip = compare(CONVERGED, rt_png(tmp_path / "direct.png", "--max-depth", "2")).flip
    assert flip > 3 * SMALL_FLIP, f"mean FLIP {flip:.4f}"
