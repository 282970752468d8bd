"""EXR output with layers (beauty plus albedo, normal, depth, samples) from the primary hit,
and the latitude-longitude environment background. Expected values come from the scene's
geometry, computed here."""
from __future__ import annotations

import math

import numpy as np
import OpenEXR
import pytest
from PIL import Image

from raytracer.driver import RenderSettings, render_job

# One red sphere of radius 1 at z = -5 seen head-on; the camera at the origin.
SPHERE = """\
red = gr.material({0.8, 0.1, 0.1}, {0, 0, 0}, 1)
root = gr.node('root')
s = gr.nh_sphere('s', {0, 0, -5}, 1)
s:set_material(red)
root:add_child(s)
gr.render(root, 'out.exr', 33, 33, {0, 0, 0}, {0, 0, -1}, {0, 1, 0}, 30, {1, 1, 1}, {}, OPTIONS)
"""


def read_exr(path):
    with OpenEXR.File(str(path), separate_channels=True) as f:
        return {k: v.pixels for k, v in f.channels().items()}


def test_exr_has_beauty_albedo_normal_depth_and_samples(write, run_rt, tmp_path):
    scene = write("s.lua", SPHERE.replace("OPTIONS", "{spp = 4, background = {0, 0, 0}}"))
    r = run_rt(scene, "-q", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    ch = read_exr(tmp_path / "out.exr")
    assert sorted(ch) == ["B", "G", "R", "albedo.B", "albedo.G", "albedo.R", "depth", "normal.B", "normal.G",
                          "normal.R", "samples"]
    c = 16   # the centre pixel looks straight at the sphere's nearest point (0, 0, -4)
    assert abs(ch["depth"][c, c] - 4.0) < 1e-3
    assert np.allclose([ch["normal.R"][c, c], ch["normal.G"][c, c], ch["normal.B"][c, c]], [0, 0, 1], atol=5e-3)
    assert np.allclose([ch["albedo.R"][c, c], ch["albedo.G"][c, c], ch["albedo.B"][c, c]], [0.8, 0.1, 0.1])
    # Corners miss: depth infinite, albedo and normal zero, beauty the black background.
    assert math.isinf(ch["depth"][0, 0]) and ch["albedo.R"][0, 0] == 0 and ch["normal.B"][0, 0] == 0
    assert (ch["samples"] == 4).all()
    # Depth along each pixel's centre ray against the ray-sphere distance, where all 4 samples hit.
    t = math.tan(math.radians(15))
    for px, py in [(16, 10), (20, 16), (13, 19)]:
        d = np.array([(2 * (px + 0.5) / 33 - 1) * t, (1 - 2 * (py + 0.5) / 33) * t, -1.0])
        d /= np.linalg.norm(d)
        b = d @ np.array([0, 0, -5.0])
        dist = b - math.sqrt(b * b - 24)
        assert abs(ch["depth"][py, px] - dist) < 0.02, (px, py)   # 4 jittered samples average near it


def test_aovs_cost_nothing_unless_asked(write, load):
    job = load(write("s.lua", SPHERE.replace("OPTIONS", "{spp = 2}")))[0]
    plain = render_job(job, RenderSettings())
    assert sorted(plain.layers) == ["samples"]
    withaov = render_job(job, RenderSettings(aovs=True))
    assert sorted(withaov.layers) == ["albedo", "depth", "normal", "samples"]
    assert np.array_equal(plain.image, withaov.image)   # asking for AOVs does not change the beauty


def write_env(path, w=64, h=32):
    """An environment that is red in the +x half, blue in the -x half (linear, EXR)."""
    u = (np.arange(w) + 0.5) / w
    env = np.zeros((h, w, 3), np.float32)
    env[:, u > 0.5] = (1, 0, 0)      # u in (0.5, 1): longitudes towards +x
    env[:, u < 0.5] = (0, 0, 1)
    with OpenEXR.File({"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage},
                      {"RGB": env}) as f:
        f.write(str(path))


def test_environment_image_is_seen_by_camera_and_mirror_rays(write, run_rt, tmp_path):
    write_env(tmp_path / "env.exr")
    # Looking along +x sees red, along -x blue; a mirror facing the camera shows what is
    # behind the camera: the camera looks along -x at a mirror, so its reflection is red (+x).
    scene = """\
    mirror = gr.material({0, 0, 0}, {0, 0, 0}, 1, 1)
    root = gr.node('root')
    s = gr.nh_sphere('m', {-10, 0, 0}, 1)
    s:set_material(mirror)
    root:add_child(s)
    gr.render(root, 'a.png', 32, 32, {0, 0, 0}, {-1, 0, 0}, {0, 1, 0}, 20, {0, 0, 0}, {},
              {background = 'env.exr'})
    gr.render(root, 'b.png', 32, 32, {0, 0, 0}, {1, 0, 0}, {0, 1, 0}, 20, {0, 0, 0}, {},
              {background = 'env.exr'})
    """
    r = run_rt(write("e.lua", scene), "-q", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    a = np.asarray(Image.open(tmp_path / "a.png")).astype(int)
    b = np.asarray(Image.open(tmp_path / "b.png")).astype(int)
    assert tuple(a[1, 1]) == (0, 0, 255)       # the corner of the -x view: blue sky
    assert tuple(a[16, 16]) == (255, 0, 0)     # the mirror's centre reflects +x: red
    assert tuple(b[16, 16]) == (255, 0, 0)     # the +x view: red


def test_png_environment_is_decoded_from_srgb(tmp_path):
    from raytracer.imageio.read import read_environment
    Image.fromarray(np.full((2, 4, 3), 188, np.uint8)).save(tmp_path / "g.png")
    env = read_environment(str(tmp_path / "g.png"))
    c = 188 / 255
    assert env.shape == (2, 4, 3) and np.allclose(env, ((c + 0.055) / 1.055) ** 2.4, atol=1e-6)


@pytest.mark.parametrize("bg, message", [("'missing.exr'", "environment image 'missing.exr' not found"),
                                         ("'sky.gif'", "ending in .exr, .png, .jpg or .jpeg expected")])
def test_environment_errors_name_the_render_line(write, run_rt, tmp_path, bg, message):
    write("e.lua", SPHERE.replace("OPTIONS", "{background = " + bg + "}"))
    r = run_rt("e.lua", "-q", cwd=tmp_path)
    assert r.returncode == 2 and r.stderr.startswith("e.lua:6: ") and message in r.stderr, r.stderr
    assert r.stderr.count("\n") == 1


def test_exr_environments_with_alpha_or_separate_channels_read(tmp_path):
    from raytracer.imageio.read import read_environment
    rgba = np.random.default_rng(0).random((3, 5, 4)).astype(np.float32)
    header = {"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage}
    with OpenEXR.File(header, {"RGBA": rgba}) as f:
        f.write(str(tmp_path / "a.exr"))
    assert np.array_equal(read_environment(str(tmp_path / "a.exr")), rgba[..., :3])
    with OpenEXR.File(header, {"Y": rgba[..., 0]}) as f:
        f.write(str(tmp_path / "y.exr"))
    from raytracer.errors import SceneError
    with pytest.raises(SceneError, match="has no R, G, B channels"):
        read_environment(str(tmp_path / "y.exr"))
