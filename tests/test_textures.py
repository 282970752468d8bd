"""Textures: image decoding, the mip pyramid, bilinear and trilinear lookups, mip level
selection from the ray footprint, procedural textures, and the receding-checkerboard test
of filtering through the whole renderer. Expected values come from numpy (independent
bilinear interpolation, block means, brute-force box averages) or closed forms."""
from __future__ import annotations

import numpy as np
import pytest
from PIL import Image
from shading_helpers import core_texture

from raytracer import _core
from raytracer.textures.image import load_levels, mip_pyramid, read_image, srgb_to_linear


def lookup(tex, uv, p=None, footprint=0.0, area=1.0):
    uv = np.atleast_2d(np.asarray(uv, float))
    n = len(uv)
    p = np.zeros((n, 3)) if p is None else np.atleast_2d(np.asarray(p, float))
    return _core.testing.texture_lookup(tex, uv, p, np.full(n, footprint, float), np.full(n, area, float))


def bilinear_numpy(img, u, v):
    """Texel centres at (i + 0.5) / W, v = 0 at the bottom row, wrapping."""
    h, w = img.shape[:2]
    x, y = u * w - 0.5, (1 - v) * h - 0.5
    x0, y0 = np.floor(x).astype(int), np.floor(y).astype(int)
    fx, fy = (x - x0)[:, None], (y - y0)[:, None]
    g = lambda yy, xx: img[yy % h, xx % w]
    return ((1 - fy) * ((1 - fx) * g(y0, x0) + fx * g(y0, x0 + 1)) +
            fy * ((1 - fx) * g(y0 + 1, x0) + fx * g(y0 + 1, x0 + 1)))


def test_srgb_decoding_matches_the_standard():
    c = np.array([0.0, 0.02, 0.04045, 0.5, 1.0])
    expected = [0.0, 0.02 / 12.92, 0.04045 / 12.92, ((0.5 + 0.055) / 1.055) ** 2.4, 1.0]
    np.testing.assert_allclose(srgb_to_linear(c), expected, rtol=1e-12)


def test_png_is_decoded_to_linear_and_exr_read_as_is(tmp_path):
    px = np.array([[[0, 128, 255], [64, 32, 16]]], np.uint8)
    Image.fromarray(px, "RGB").save(tmp_path / "a.png")
    np.testing.assert_allclose(read_image(tmp_path / "a.png"), srgb_to_linear(px / 255.0), rtol=1e-6)
    np.testing.assert_allclose(read_image(tmp_path / "a.png", decode_srgb=False), px / 255.0, rtol=1e-6)
    import OpenEXR
    data = np.random.default_rng(0).uniform(0, 4, (3, 5, 3)).astype(np.float32)
    with OpenEXR.File({"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage},
                      {"RGB": data}) as f:
        f.write(str(tmp_path / "a.exr"))
    np.testing.assert_array_equal(read_image(tmp_path / "a.exr"), data)


def test_16_bit_greyscale_png_keeps_its_precision(tmp_path):
    grey = np.array([[0, 1000, 40000, 65535]], np.uint16)
    Image.fromarray(grey).save(tmp_path / "h.png")
    img = read_image(tmp_path / "h.png", decode_srgb=False)
    np.testing.assert_allclose(img[..., 0], grey / 65535.0, rtol=1e-6)
    np.testing.assert_array_equal(img[..., 0], img[..., 2])


def test_jpeg_is_read(tmp_path):
    px = np.full((8, 8, 3), 200, np.uint8)
    Image.fromarray(px, "RGB").save(tmp_path / "a.jpg", quality=95)
    img = read_image(tmp_path / "a.jpg")
    assert img.shape == (8, 8, 3)
    np.testing.assert_allclose(img, srgb_to_linear(200 / 255), atol=0.01)


def test_nodes_sharing_material_and_texture_share_one_row(write, load):
    """surface_material deduplicates: 50 spheres with one material and one texture are
    one row; a second texture makes a second row."""
    path = write("many.lua", """\
        root = gr.node('root')
        m = gr.material{kd = {1, 1, 1}}
        t, u = gr.checker{}, gr.noise{}
        for i = 1, 50 do
          local s = gr.sphere('s' .. i); s:set_material(m); s:set_texture(t); root:add_child(s)
        end
        local last = gr.sphere('last'); last:set_material(m); last:set_texture(u); root:add_child(last)
        gr.render(root, 'x.png', 4, 4, {0, 0, 5}, {0, 0, -1}, {0, 1, 0}, 50, {0, 0, 0}, {})
    """)
    from raytracer.scene.materials import material_table
    job = load(path)[0]
    rows, textures = material_table(job.flat.materials)
    assert len(rows) == 2 and len(textures) == 2
    assert sorted(rows["texture"]) == [0, 1]


def test_images_are_read_once(tmp_path):
    Image.fromarray(np.zeros((4, 4, 3), np.uint8), "RGB").save(tmp_path / "z.png")
    assert load_levels(tmp_path / "z.png") is load_levels(tmp_path / "z.png")


def test_mip_pyramid_of_a_power_of_two_image_is_2x2_means():
    img = np.random.default_rng(1).uniform(size=(8, 8, 3)).astype(np.float32)
    levels = mip_pyramid(img)
    assert [l.shape[:2] for l in levels] == [(8, 8), (4, 4), (2, 2), (1, 1)]
    for fine, coarse in zip(levels, levels[1:]):
        h, w = coarse.shape[:2]
        np.testing.assert_allclose(coarse, fine.reshape(h, 2, w, 2, 3).mean(axis=(1, 3)), rtol=1e-6)


def test_mip_pyramid_of_an_odd_image_keeps_the_mean_and_area_weights():
    img = np.random.default_rng(2).uniform(size=(5, 3, 3))
    levels = mip_pyramid(img)
    assert [l.shape[:2] for l in levels] == [(5, 3), (2, 1), (1, 1)]
    for l in levels:
        np.testing.assert_allclose(l.mean(axis=(0, 1)), img.mean(axis=(0, 1)), rtol=1e-5)
    # Level 1 row 0 covers input rows [0, 2.5): rows 0 and 1 whole, half of row 2.
    col = img.mean(axis=1)
    np.testing.assert_allclose(levels[1][0, 0], (col[0] + col[1] + 0.5 * col[2]) / 2.5, rtol=1e-5)


def test_bilinear_lookup_matches_numpy():
    rng = np.random.default_rng(3)
    img = rng.uniform(size=(5, 7, 3)).astype(np.float32)
    uv = rng.uniform(-1.5, 2.5, size=(300, 2))
    colour, lod = lookup(core_texture(levels=[img]), uv)
    np.testing.assert_allclose(colour, bilinear_numpy(img.astype(float), uv[:, 0], uv[:, 1]), atol=1e-6)
    assert np.all(lod == 0)


def test_texel_centres_are_exact_and_v_runs_up():
    img = np.arange(12, dtype=np.float32).reshape(2, 2, 3)
    c, _ = lookup(core_texture(levels=[img]), [[0.25, 0.75], [0.75, 0.75], [0.25, 0.25]])
    np.testing.assert_allclose(c, [img[0, 0], img[0, 1], img[1, 0]])


def test_scale_and_offset_move_the_lookup():
    rng = np.random.default_rng(4)
    img = rng.uniform(size=(6, 6, 3)).astype(np.float32)
    uv = rng.uniform(0, 1, (50, 2))
    plain, _ = lookup(core_texture(levels=[img]), uv * [3, 2] + [0.1, 0.3])
    moved, _ = lookup(core_texture(levels=[img], scale=(3, 2, 1), offset=(0.1, 0.3, 0)), uv)
    np.testing.assert_allclose(moved, plain, atol=1e-6)


def test_mip_level_from_the_footprint():
    """64x64 texels over a uv square of area 4 (scene units^2): 32 texels per unit, so a
    footprint of f units spans 32 f texels and the level is log2(32 f)."""
    levels = mip_pyramid(np.zeros((64, 64, 3), np.float32))
    f = np.array([1 / 64, 1 / 32, 1 / 8, 1.0, 4.0])
    for fp in f:
        _, lod = lookup(core_texture(levels=levels), [[0.5, 0.5]], footprint=fp, area=4.0)
        assert lod[0] == pytest.approx(np.log2(32 * fp))
        # Repeating the image twice in u and v packs twice the texels per unit: one level up.
        _, lod2 = lookup(core_texture(levels=levels, scale=(2, 2, 1)), [[0.5, 0.5]], footprint=fp, area=4.0)
        assert lod2[0] == pytest.approx(np.log2(32 * fp) + 1)


def test_trilinear_blends_the_two_nearest_levels():
    # Level k is filled with the value k: the lookup returns the level, clamped to 0..3.
    levels = [np.full((8 >> k, 8 >> k, 3), float(k), np.float32) for k in range(4)]
    tex = core_texture(levels=levels)
    for fp, want in [(1 / 16, 0.0), (1 / 8, 0.0), (0.2, np.log2(8 * 0.2)), (0.5, 2.0), (0.7, np.log2(5.6)), (5, 3.0)]:
        c, lod = lookup(tex, [[0.3, 0.6]], footprint=fp, area=1.0)
        assert lod[0] == pytest.approx(np.log2(8 * fp))
        np.testing.assert_allclose(c[0], want, atol=1e-6)


def checker_numpy(p):
    """a (1) where floor(x + 1/2) + floor(y + 1/2) + floor(z + 1/2) is even, else b (0)."""
    return (np.floor(np.asarray(p) + 0.5).sum(axis=-1) % 2 == 0).astype(float)


def test_checker_unfiltered_is_the_3d_parity():
    rng = np.random.default_rng(5)
    p = rng.uniform(-3, 3, (400, 3))
    c, _ = lookup(core_texture(kind="checker", a=(1, 1, 1), b=(0, 0, 0)), np.zeros((400, 2)), p)
    np.testing.assert_array_equal(c[:, 0], checker_numpy(p))
    # scale 2 halves the cells; a and b are the two colours.
    c, _ = lookup(core_texture(kind="checker", scale=(2, 2, 2), a=(0.2, 0.4, 0.6), b=(1, 0, 0)), np.zeros((400, 2)), p)
    want = checker_numpy(2 * p)[:, None]
    np.testing.assert_allclose(c, want * [0.2, 0.4, 0.6] + (1 - want) * [1, 0, 0], atol=1e-12)


def test_checker_filtered_is_its_box_average():
    """The filtered checker is the exact average over a cube of side `footprint`:
    compared with a brute-force average over a 40^3 grid of points in that cube."""
    rng = np.random.default_rng(6)
    g = (np.arange(40) + 0.5) / 40 - 0.5
    grid = np.stack(np.meshgrid(g, g, g, indexing="ij"), -1).reshape(-1, 3)
    for _ in range(6):
        p, w = rng.uniform(-2, 2, 3), rng.uniform(0.3, 1.7)
        c, _ = lookup(core_texture(kind="checker", a=(1, 1, 1), b=(0, 0, 0)), [[0, 0]], [p], footprint=w)
        assert c[0, 0] == pytest.approx(checker_numpy(p + w * grid).mean(), abs=0.02)
    c, _ = lookup(core_texture(kind="checker"), [[0, 0]], [[0.3, 0.1, 0.7]], footprint=50.0)
    assert c[0, 0] == pytest.approx(0.5, abs=0.02)  # far away: the mean colour, not noise


def test_perlin_noise_vanishes_on_the_lattice_and_is_deterministic():
    lattice = np.array([[0, 0, 0], [1, 2, 3], [-4, 5, 7], [10, -3, 2]], float)
    c, _ = lookup(core_texture(kind="noise", octaves=1, a=(0.3, 0.3, 0.3), b=(1, 1, 1)), np.zeros((4, 2)), lattice)
    np.testing.assert_allclose(c, 0.3, atol=1e-12)   # turbulence |noise| = 0 there: colour a
    p = np.random.default_rng(7).uniform(-5, 5, (2000, 3))
    c1, _ = lookup(core_texture(kind="noise"), np.zeros((2000, 2)), p)
    c2, _ = lookup(core_texture(kind="noise"), np.zeros((2000, 2)), p)
    np.testing.assert_array_equal(c1, c2)
    assert c1.min() >= 0 and c1.max() <= 1 and c1.std() > 0.05
    # Continuity: neighbours 1e-4 apart differ by little.
    c3, _ = lookup(core_texture(kind="noise"), np.zeros((2000, 2)), p + 1e-4)
    assert np.abs(c3 - c1).max() < 5e-3


def test_marble_and_wood_stay_between_their_colours():
    p = np.random.default_rng(8).uniform(-3, 3, (1000, 3))
    for kind in ("marble", "wood"):
        c, _ = lookup(core_texture(kind=kind, a=(0.1, 0.2, 0.3), b=(0.9, 0.8, 0.7)), np.zeros((1000, 2)), p)
        t = (c - [0.1, 0.2, 0.3]) / [0.8, 0.6, 0.4]
        assert t.min() >= -1e-9 and t.max() <= 1 + 1e-9 and t.std() > 0.1
        np.testing.assert_allclose(t[:, 0], t[:, 1], atol=1e-9)  # one blend factor for all channels


# -- through the renderer: a receding checkerboard -----------------------------------
PLANE_SCENE = """\
floor = gr.cube('floor')
floor:scale(200, 1, 200)
floor:translate(-100, -1, -100)
floor:set_material(gr.material{kd = {1, 1, 1}})
floor:set_texture(gr.texture('checker.png', {scale = 50}))
root = gr.node('root')
root:add_child(floor)
gr.render(root, 'plane.png', 64, 48, {0, 1, 0}, {0, -0.15, -1}, {0, 1, 0}, 50, {1, 1, 1}, {})
"""


def test_receding_checkerboard_does_not_alias(tmp_path):
    """One sample a pixel with the texture filtered by the ray footprint, against the
    pixel-box average (256 jittered samples of the point-sampled texture): far off, where
    each pixel covers many checks, point sampling at 1 spp is noise (it aliases and would
    shimmer as the camera moves) and the filtered image stays close to the average."""
    from raytracer.api import load
    from raytracer.driver import build_core_scene

    cells = np.indices((64, 64)).sum(axis=0) // 8 % 2
    Image.fromarray((cells[..., None] * 255).repeat(3, -1).astype(np.uint8), "RGB").save(tmp_path / "checker.png")
    (tmp_path / "plane.lua").write_text(PLANE_SCENE)
    job = load(tmp_path / "plane.lua")[0]
    scene, camera = build_core_scene(job), job.camera(64, 48)

    def shoot(spp, filtering, seed=0):
        # Pixel centres for 1 spp, else uniform jitter over each pixel; each pixel the
        # plain mean of its samples (written out here, independent of rt's sampler and film).
        ys, xs = np.mgrid[0:48, 0:64]
        corner = np.stack([xs, ys], -1).reshape(-1, 1, 2).astype(np.float64)
        if spp == 1:
            offsets = np.full((1, 1, 2), 0.5)
        else:
            offsets = np.random.default_rng(seed).random((64 * 48, spp, 2))
        xy = (corner + offsets).reshape(-1, 2).astype(np.float32)
        opts = _core.IntegratorOptions(ambient=[1, 1, 1], background_top=[0, 0, 0], background_bottom=[0, 0, 0],
                                       max_depth=0, threads=0, texture_filtering=filtering)
        radiance = _core.testing.render_whitted(scene, camera, xy, opts)[0]
        return radiance.reshape(48, 64, spp, 3).mean(axis=2)

    filtered, point, box = shoot(1, True), shoot(1, False), shoot(256, False, seed=3)
    far = slice(12, 30)  # the plane's rows nearest the horizon
    err_filtered = np.abs(filtered[far] - box[far]).mean()
    err_point = np.abs(point[far] - box[far]).mean()
    assert err_point > 0.15, "the test scene should alias without filtering"
    assert err_filtered < 0.3 * err_point, (err_filtered, err_point)
    # Close up the checks stay sharp: the nearest rows match the point-sampled image.
    near = slice(42, 48)
    assert np.abs(filtered[near] - point[near]).mean() < 0.03


def test_mip_levels_rise_towards_the_horizon(tmp_path):
    """Along the receding plane the level chosen grows steadily with distance: probed with
    a pyramid whose level k is filled with the value k (the image shows the level)."""
    from raytracer.api import load
    from raytracer.driver import build_core_scene

    Image.fromarray(np.zeros((64, 64, 3), np.uint8), "RGB").save(tmp_path / "checker.png")
    (tmp_path / "plane.lua").write_text(PLANE_SCENE)
    job = load(tmp_path / "plane.lua")[0]
    tex = next(m.texture for m in job.flat.materials if m.texture is not None)
    tex.levels = [np.full_like(l, k) for k, l in enumerate(tex.levels)]
    tex.colorspace = "linear"   # these levels as they are (an 'auto' image is re-read as stored)
    scene, camera = build_core_scene(job), job.camera(64, 48)
    xy = np.array([[32.5, y + 0.5] for y in range(18, 48)], np.float32)  # row 17 is the horizon
    opts = _core.IntegratorOptions(ambient=[1, 1, 1], background_top=[0, 0, 0], background_bottom=[0, 0, 0],
                                   max_depth=0, threads=1)
    level = _core.testing.render_whitted(scene, camera, xy, opts)[0][:, 0]
    assert np.all(np.diff(level) <= 1e-6), level          # rows further down are nearer
    assert level[0] > 3 and level[-1] < 1.5, level


def test_solid_textures_move_with_their_object_unless_in_world_space():
    """An object-space checker is carved through the object: moving and turning the box and
    the camera together leaves the image as it was. In world space it changes."""
    from shading_helpers import box_scene, material, render_one, rotate_y, translate

    xy = [[x + 0.5, y + 0.5] for y in range(12) for x in range(12)]
    move = translate(0.37, -0.21, 0.6) @ rotate_y(30)

    def image(world_space: bool, m):
        tex = core_texture(kind="checker", scale=(4, 4, 4), a=(1, 1, 1), b=(0, 0, 0), world_space=world_space)
        scene = box_scene([m @ translate(-0.5, -0.5, -0.5)], [material(kd=(1, 1, 1), texture=0)], [tex])
        eye = (m @ [0.2, 0.9, 2.5, 1])[:3]
        view = (m[:3, :3] @ np.array([-0.1, -0.35, -1.0]))
        up = m[:3, :3] @ np.array([0, 1.0, 0])
        return render_one(scene, eye, view, up=up, ambient=(1, 1, 1), max_depth=0, background=(0.5, 0.5, 0.5),
                          width=12, height=12, film=xy, fovy=40)

    still, moved = image(False, np.eye(4)), image(False, move)
    assert still.std() > 0.1                   # the checks are in view
    np.testing.assert_allclose(moved, still, atol=1e-4)
    assert np.abs(image(True, move) - image(True, np.eye(4))).mean() > 0.05
