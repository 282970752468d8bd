"""Camera models (ext/cameras/camera.h), through _core.testing.camera_rays and whole renders:
thin lens focuses at focal_distance, ortho has no perspective, the panorama covers the
sphere, the fisheye is equidistant. Expected values come from the formulas in numpy."""
from __future__ import annotations

import math

import numpy as np
import pytest

from raytracer.driver import RenderSettings, render_job
from raytracer.scene.job import LENS_TYPES

W, H = 64, 48
EYE, VIEW, UP = (1.0, 2.0, 3.0), (0.0, -0.5, -2.0), (0.0, 1.0, 0.0)


def camera(lens="pinhole", **fields):
    c = {"eye": EYE, "view": VIEW, "up": UP, "fovy": 50.0, "width": W, "height": H, "lens": LENS_TYPES[lens]}
    c.update(fields)
    return c


def frame():
    f = np.array(VIEW) / np.linalg.norm(VIEW)
    r = np.cross(f, UP)
    r /= np.linalg.norm(r)
    return f, r, np.cross(r, f)


def film(xy, lens_uv=(0.5, 0.5)):
    xy = np.atleast_2d(np.asarray(xy, np.float32))
    out = np.zeros((len(xy), 5), np.float32)
    out[:, :2] = xy
    out[:, 2:4] = lens_uv
    return out


def pinhole_direction(fx, fy, fovy=50.0):
    f, r, u = frame()
    t = math.tan(math.radians(fovy) / 2)
    sy = (1 - 2 * fy / H) * t
    sx = (2 * fx / W - 1) * t * W / H
    d = f + r * sx + u * sy
    return d / np.linalg.norm(d)


def test_thin_lens_rays_from_every_lens_point_meet_on_the_focal_plane(core):
    fd = 7.5
    f, _, _ = frame()
    rng = np.random.default_rng(0)
    lens_uv = rng.random((200, 2)).astype(np.float32)
    for fx, fy in [(0.5, 0.5), (32, 24), (63.9, 10.25)]:
        samples = film(np.tile([fx, fy], (200, 1)))
        samples[:, 2:4] = lens_uv
        o, d, ok = core.testing.camera_rays(camera("thin", aperture=0.8, focal_distance=fd), samples)
        assert ok.all()
        # Every origin lies on the lens disc (radius 0.4 in the plane through the eye).
        off = o - np.array(EYE)
        assert np.abs(off @ f).max() < 1e-12 and np.linalg.norm(off, axis=1).max() <= 0.4 + 1e-12
        assert np.linalg.norm(off, axis=1).max() > 0.3   # the aperture is used
        # Each ray reaches the focal plane at the pinhole ray's point there.
        t = (fd - (off @ f)) / (d @ f)
        hit = o + d * t[:, None]
        p = pinhole_direction(fx, fy)
        want = np.array(EYE) + p * fd / (p @ f)
        assert np.abs(hit - want).max() < 1e-5


def test_concentric_disc_covers_the_lens_uniformly(core):
    # The mean squared radius of a uniform disc of radius R is R^2 / 2.
    g = (np.arange(64) + 0.5) / 64
    uv = np.stack(np.meshgrid(g, g), -1).reshape(-1, 2).astype(np.float32)
    samples = film(np.tile([32, 24], (len(uv), 1)))
    samples[:, 2:4] = uv
    o, _, _ = core.testing.camera_rays(camera("thin", aperture=2.0, focal_distance=3), samples)
    r2 = np.sum((o - np.array(EYE)) ** 2, axis=1)
    assert abs(r2.mean() - 0.5) < 0.01


def test_pinhole_and_zero_aperture_thin_lens_agree(core):
    xy = np.random.default_rng(1).random((100, 2)) * [W, H]
    o1, d1, _ = core.testing.camera_rays(camera("pinhole"), film(xy))
    o2, d2, _ = core.testing.camera_rays(camera("thin", aperture=0.0, focal_distance=4.0), film(xy))
    assert np.allclose(o1, o2) and np.allclose(d1, d2, atol=1e-12)
    want = np.array([pinhole_direction(x, y) for x, y in xy])
    assert np.allclose(d1, want, atol=1e-6)


def test_ortho_rays_are_parallel_and_span_the_pinhole_view_at_the_focal_distance(core):
    fd = 5.0
    f, r, u = frame()
    xy = np.array([[0, 0], [W, 0], [0, H], [W, H], [W / 2, H / 2]], np.float32)
    o, d, ok = core.testing.camera_rays(camera("ortho", focal_distance=fd), film(xy))
    assert ok.all() and np.allclose(d, f)
    half_h = fd * math.tan(math.radians(25))
    half_w = half_h * W / H
    rel = o - np.array(EYE)
    assert np.allclose(rel[4], 0)
    assert np.allclose(rel[0], -r * half_w + u * half_h)
    assert np.allclose(rel[3], r * half_w - u * half_h)


def test_panorama_covers_the_whole_sphere(core):
    ys, xs = np.mgrid[0:180, 0:360]
    xy = np.stack([(xs + 0.5) * W / 360, (ys + 0.5) * H / 180], -1).reshape(-1, 2)
    _, d, ok = core.testing.camera_rays(camera("panorama"), film(xy))
    assert ok.all()
    f, r, u = frame()
    lon = np.degrees(np.arctan2(d @ r, d @ f))
    lat = np.degrees(np.arcsin(np.clip(d @ u, -1, 1)))
    assert lon.min() < -179 and lon.max() > 179 and lat.min() < -89 and lat.max() > 89
    # Longitude grows linearly along x, latitude falls linearly down the image.
    assert np.allclose(lon.reshape(180, 360)[90], np.arange(360) - 179.5, atol=1e-4)
    assert np.allclose(lat.reshape(180, 360)[:, 90], 89.5 - np.arange(180), atol=1e-4)
    # No direction is far from some ray: 300 random directions all within 1 degree.
    v = np.random.default_rng(2).normal(size=(300, 3))
    v /= np.linalg.norm(v, axis=1, keepdims=True)
    assert np.degrees(np.arccos(np.clip((v @ d.T).max(axis=1), -1, 1))).max() < 1.0
    _, centre, _ = core.testing.camera_rays(camera("panorama"), film([[W / 2, H / 2]]))
    assert np.allclose(centre[0], f)


def test_fisheye_is_equidistant_inside_its_circle(core):
    fov = 150.0
    f, r, u = frame()
    radius_px = min(W, H) / 2
    xy = np.array([[W / 2 + k * radius_px / 4, H / 2] for k in range(5)] + [[1, 1]], np.float32)
    _, d, ok = core.testing.camera_rays(camera("fisheye", fov=fov), film(xy))
    assert ok.tolist() == [True] * 5 + [False]   # the corner is outside the image circle
    angles = np.degrees(np.arccos(np.clip(d[:5] @ f, -1, 1)))
    assert np.allclose(angles, [0, fov / 8, fov / 4, 3 * fov / 8, fov / 2], atol=1e-6)
    assert (d[1:5] @ r > 0).all()   # right of the centre looks right


# -- whole renders --------------------------------------------------------------------
DOF_SCENE = """\
white = gr.material({{0.9, 0.9, 0.9}}, {{0, 0, 0}}, 1)
root = gr.node('root')
near = gr.nh_sphere('near', {{-0.8, 0, -{near}}}, 0.5)
near:set_material(white)
root:add_child(near)
far = gr.nh_sphere('far', {{0.8, 0, -{far}}}, 0.5)
far:set_material(white)
root:add_child(far)
gr.render(root, 'x.png', 64, 32, {{0, 0, 0}}, {{0, 0, -1}}, {{0, 1, 0}}, 30, {{1, 1, 1}}, {{}},
          {{background = {{0, 0, 0}}{opts}}})
"""


def test_a_point_at_the_focal_distance_stays_sharp_and_others_blur(write, load):
    # Two spheres, one at the focal distance (5) and one at 9: with a wide aperture the
    # focused one's pixels match the pinhole render; the other's edge spreads.
    pin = load(write("a.lua", DOF_SCENE.format(near=5, far=9, opts="")))[0]
    thin = load(write("b.lua", DOF_SCENE.format(
        near=5, far=9, opts=", lens = {type = 'thin', aperture = 0.6, focal_distance = 5}")))[0]
    a = render_job(pin, RenderSettings(spp=256)).image[..., 0]
    b = render_job(thin, RenderSettings(spp=256)).image[..., 0]
    left, right = slice(0, 32), slice(32, 64)
    assert np.abs(a[:, left] - b[:, left]).max() < 0.08      # in focus: same picture, a little noise
    assert np.abs(a[:, right] - b[:, right]).max() > 0.2     # out of focus: the edge moved
    # The blurred sphere keeps its light (energy) but spreads it over more pixels.
    assert abs(a[:, right].sum() - b[:, right].sum()) < 0.03 * a[:, right].sum()
    assert (b[:, right] > 0.01).sum() > 1.3 * (a[:, right] > 0.01).sum()


def test_ortho_images_do_not_shrink_with_distance(write, load):
    # Without perspective the sphere at 9 is drawn the same size as the one at 5.
    job = load(write("o.lua", DOF_SCENE.format(near=5, far=9, opts=", lens = {type = 'ortho', focal_distance = 2}")))[0]
    img = render_job(job, RenderSettings(spp=16)).image[..., 0]
    left, right = (img[:, :32] > 0.5).sum(), (img[:, 32:] > 0.5).sum()
    assert left > 50 and abs(left - right) <= 0.02 * left
    # The view is 2 * 2 * tan(15 deg) = 1.07 high: a sphere of radius 0.5 fills 93% of the height.
    rows = (img > 0.5).any(axis=1).sum()
    assert abs(rows - 32 * 1.0 / (4 * math.tan(math.radians(15)))) <= 1.5


@pytest.mark.slow
def test_fisheye_corners_are_black_and_lens_errors_are_clear(write, load, run_rt, tmp_path):
    job = load(write("f.lua", DOF_SCENE.format(near=5, far=9, opts=", lens = {type = 'fisheye'}")))[0]
    img = render_job(job, RenderSettings(background=((1, 1, 1), (1, 1, 1)))).image
    assert (img[0, 0] == 0).all() and (img[16, 32] > 0).all()
    bad = write("bad.lua", DOF_SCENE.format(near=5, far=9, opts=", lens = {type = 'thinn'}"))
    r = run_rt(bad, "-q", cwd=tmp_path)
    assert r.returncode == 2 and "did you mean 'thin'" in r.stderr and r.stderr.count("\n") == 1
    bad = write("bad2.lua", DOF_SCENE.format(near=5, far=9, opts=", lens = {type = 'thin', aperture = -1}"))
    r = run_rt(bad, "-q", cwd=tmp_path)
    assert r.returncode == 2 and "aperture: a lens diameter from 0 to 1e+09 expected, got -1" in r.stderr


@pytest.mark.slow
def test_cli_lens_flags_override_the_table(write, tmp_path, run_rt):
    from PIL import Image
    scene = write("c.lua", DOF_SCENE.format(near=5, far=9, opts=", lens = {type = 'thin', aperture = 1}"))
    r = run_rt(scene, "--lens", "fisheye", "--fov", "120", "-o", tmp_path / "f.png", "--background", "1,1,1",
               "-q", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    img = np.asarray(Image.open(tmp_path / "f.png"))
    assert (img[0, 0] == 0).all()
    r = run_rt(scene, "--lens", "fishey", cwd=tmp_path)
    assert r.returncode == 2 and "did you mean 'fisheye'" in r.stderr
