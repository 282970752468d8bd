"""No shadow acne or self-intersection at any scene scale. One scene (a lit sphere resting
on a slab) is rendered at scales 0.01, 1, 100 and 10^4, camera and light scaled alike,
with a falloff that does not depend on distance: the images must be the same at every
scale, and must match the classic lighting model evaluated here in numpy (a speckle of
self-shadow shows as an ambient-only pixel where light is expected)."""
from __future__ import annotations

import math

import numpy as np
import pytest

SCALES = [0.01, 1.0, 100.0, 1e4]
W, H = 96, 72
KD = np.array([0.7, 0.6, 0.5])
AMBIENT = 0.1
LIGHT_I = 0.8
EYE, VIEW, UP, FOVY = np.array([0.0, 3, 8]), np.array([0.0, -3, -8]), np.array([0.0, 1, 0]), 45.0
LIGHT = np.array([3.0, 6, 5])
SPHERE_C, SPHERE_R = np.array([0.0, 1, 0]), 1.0
SLAB_LO, SLAB_HI = np.array([-4.0, -1, -4]), np.array([4.0, 0, 4])


def scene_text(k: float, ground: str, reflect: float = 0.0) -> str:
    if ground == "box":
        ground_lua = f"""
            local g = gr.cube('slab')
            g:scale({8 * k!r}, {k!r}, {8 * k!r})
            g:translate({-4 * k!r}, {-k!r}, {-4 * k!r})"""
    else:  # the slab's top as a two-triangle mesh, placed by a scale
        ground_lua = f"""
            local g = gr.mesh('top', 'top.obj')
            g:scale({k!r}, {k!r}, {k!r})"""
    refl = f", {reflect!r}" if reflect else ""
    return f"""
        local root = gr.node('root')
        local m = gr.material({{{KD[0]}, {KD[1]}, {KD[2]}}}, {{0, 0, 0}}, 10{refl})
        {ground_lua}
        g:set_material(m)
        root:add_child(g)
        local s = gr.nh_sphere('ball', {{0, {k!r}, 0}}, {k!r})
        s:set_material(m)
        root:add_child(s)
        local l = gr.light({{{3 * k!r}, {6 * k!r}, {5 * k!r}}}, {{{LIGHT_I}, {LIGHT_I}, {LIGHT_I}}}, {{1, 0, 0}})
        gr.render(root, 'offsets.png', {W}, {H}, {{0, {3 * k!r}, {8 * k!r}}}, {{0, -3, -8}}, {{0, 1, 0}},
                  {FOVY}, {{{AMBIENT}, {AMBIENT}, {AMBIENT}}}, {{l}})
    """


TOP_OBJ = "v -4 0 -4\nv -4 0 4\nv 4 0 4\nv 4 0 -4\nf 1 2 3\nf 1 3 4\n"


def render_at(write, k, ground, reflect=0.0):
    from raytracer.api import render

    write("top.obj", TOP_OBJ)
    name = f"offsets_{ground}_{reflect}_{k:g}.lua"
    path = write(name, scene_text(k, ground, reflect))
    return render(path)


# -- the classic model in numpy, at scale 1 ----------------------------------------------------
def primary_rays():
    f = VIEW / np.linalg.norm(VIEW)
    r = np.cross(f, UP)
    r /= np.linalg.norm(r)
    u = np.cross(r, f)
    th = math.tan(math.radians(FOVY) / 2)
    fx, fy = np.meshgrid(np.arange(W) + 0.5, np.arange(H) + 0.5)
    sx = (2 * fx / W - 1) * th * (W / H)
    sy = (1 - 2 * fy / H) * th
    d = f + sx[..., None] * r + sy[..., None] * u
    return (d / np.linalg.norm(d, axis=-1, keepdims=True)).reshape(-1, 3)


def hit_sphere(o, d):
    oc = o - SPHERE_C
    b = np.einsum("ij,ij->i", oc, d)
    c = np.einsum("ij,ij->i", oc, oc) - SPHERE_R ** 2
    disc = b * b - c
    t = np.where(disc >= 0, -b - np.sqrt(np.maximum(disc, 0)), np.inf)
    # how close the line passes to the silhouette, as a fraction of the radius
    closeness = np.abs(np.sqrt(np.maximum(np.einsum("ij,ij->i", oc, oc) - b * b, 0)) - SPHERE_R)
    return np.where(t > 0, t, np.inf), closeness


def hit_slab(o, d, top_only):
    with np.errstate(divide="ignore", invalid="ignore"):
        t0, t1 = (SLAB_LO - o) / d, (SLAB_HI - o) / d
    tn, tf = np.minimum(t0, t1).max(axis=1), np.maximum(t0, t1).min(axis=1)
    t = np.where((tn <= tf) & (tn > 0), tn, np.inf)
    p = o + d * np.where(np.isfinite(t), t, 0)[:, None]
    on_top = np.abs(p[:, 1] - SLAB_HI[1]) < 1e-9
    if top_only:
        t = np.where(on_top, t, np.inf)
    n = np.zeros_like(p)
    ax = np.argmax(np.abs(p - (SLAB_LO + SLAB_HI) / 2) / ((SLAB_HI - SLAB_LO) / 2), axis=1)
    n[np.arange(len(p)), ax] = np.sign((p - (SLAB_LO + SLAB_HI) / 2)[np.arange(len(p)), ax])
    # distance from the face's edges (small near an edge of the slab)
    rel = np.minimum(np.abs(p - SLAB_LO), np.abs(p - SLAB_HI))
    rel[np.arange(len(p)), ax] = np.inf
    return t, n, rel.min(axis=1)


def expected_image(top_only):
    """(H*W, 3) classic shading, and a mask of pixels safely away from every edge,
    silhouette, shadow boundary and terminator."""
    d = primary_rays()
    o = np.broadcast_to(EYE, d.shape)
    ts, close = hit_sphere(o, d)
    tb, nb, edge = hit_slab(o, d, top_only)
    sphere_first = ts < tb
    t = np.minimum(ts, tb)
    hit = np.isfinite(t)
    p = o + d * np.where(hit, t, 0)[:, None]
    n = np.where(sphere_first[:, None], (p - SPHERE_C) / SPHERE_R, nb)
    to = LIGHT - p
    dist = np.linalg.norm(to, axis=1)
    l = to / dist[:, None]
    ndl = np.einsum("ij,ij->i", n, l)
    # shadow of the sphere on the slab: how close the segment p -> light passes the centre
    s = np.clip(np.einsum("ij,ij->i", SPHERE_C - p, l), 0, dist)
    gap = np.linalg.norm(p + l * s[:, None] - SPHERE_C, axis=1) - SPHERE_R
    shadowed = (~sphere_first) & (gap < 0)
    lit = (ndl > 0) & ~shadowed
    colour = KD * AMBIENT + np.where(lit, ndl, 0)[:, None] * KD * LIGHT_I
    safe = hit & (np.abs(ndl) > 0.03)
    safe &= np.where(sphere_first, close > 0.02, (edge > 0.02) & (np.abs(gap) > 0.02))
    return colour, safe


@pytest.fixture(scope="module")
def images(tmp_path_factory):
    out = {}
    base = tmp_path_factory.mktemp("offsets")

    def write(name, text):
        import textwrap
        p = base / name
        p.write_text(textwrap.dedent(text))
        return p

    for ground in ("box", "mesh"):
        for k in SCALES:
            out[ground, k] = render_at(write, k, ground)
        for k in (1.0, 1e4):
            out[ground + "-mirror", k] = render_at(write, k, ground, reflect=0.5)
    return out


@pytest.mark.parametrize("k", SCALES, ids=[f"scale {k:g}" for k in SCALES])
@pytest.mark.parametrize("ground", ["box", "mesh"])
def test_matches_the_classic_model(images, ground, k):
    expected, safe = expected_image(top_only=(ground == "mesh"))
    assert safe.sum() > 0.4 * W * H, "the comparison must cover most of the image"
    img = images[ground, k].reshape(-1, 3).astype(np.float64)
    err = np.abs(img - expected).max(axis=1)
    bad = safe & (err > 2e-3)
    dark = safe & (img.sum(axis=1) < expected.sum(axis=1) - 0.02)
    assert not dark.any(), f"{dark.sum()} dark speckles (self-shadowing) at scale {k:g}"
    assert not bad.any(), f"{bad.sum()} pixels off the classic model at scale {k:g}, worst {err[safe].max():.4f}"


@pytest.mark.parametrize("k", [s for s in SCALES if s != 1.0], ids=[f"scale {k:g}" for k in SCALES if k != 1.0])
@pytest.mark.parametrize("ground", ["box", "mesh"])
def test_same_image_at_every_scale(images, ground, k):
    a, b = images[ground, 1.0], images[ground, k]
    diff = np.abs(a - b).max(axis=2)
    # only a pixel or two along silhouettes may round the other way
    assert (diff > 1e-3).mean() < 0.003, f"{(diff > 1e-3).sum()} pixels differ at scale {k:g}"


@pytest.mark.parametrize("ground", ["box", "mesh"])
def test_mirror_ground_same_at_scale_10000(images, ground):
    """Reflected rays start off the surface too: no speckles in the mirror either."""
    a, b = images[ground + "-mirror", 1.0], images[ground + "-mirror", 1e4]
    diff = np.abs(a - b).max(axis=2)
    assert (diff > 1e-3).mean() < 0.003
    # and the mirror really reflects: the ground differs from the matte one
    assert np.abs(a - images[ground, 1.0]).max() > 0.05


# -- only what lies between the point and the light blocks it ----------------------------------
@pytest.mark.parametrize("k", [0.01, 1.0, 1e4], ids=["scale 0.01", "scale 1", "scale 10000"])
def test_geometry_beyond_the_light_casts_no_shadow(write, k):
    """A light hangs between the slab and a big sphere above it: the sphere must not
    shadow the slab (shadow rays end at the light)."""
    from raytracer.api import render

    light = np.array([0.0, 2.0, 0.0])
    big_c, big_r = np.array([0.0, 4.0, 0.0]), 1.5
    path = write(f"beyond_{k:g}.lua", f"""
        local root = gr.node('root')
        local m = gr.material({{{KD[0]}, {KD[1]}, {KD[2]}}}, {{0, 0, 0}}, 10)
        local g = gr.cube('slab')
        g:scale({8 * k!r}, {k!r}, {8 * k!r})
        g:translate({-4 * k!r}, {-k!r}, {-4 * k!r})
        g:set_material(m)
        root:add_child(g)
        local s = gr.nh_sphere('above', {{0, {4 * k!r}, 0}}, {1.5 * k!r})
        s:set_material(m)
        root:add_child(s)
        local l = gr.light({{0, {2 * k!r}, 0}}, {{{LIGHT_I}, {LIGHT_I}, {LIGHT_I}}}, {{1, 0, 0}})
        gr.render(root, 'beyond.png', {W}, {H}, {{0, {3 * k!r}, {8 * k!r}}}, {{0, -3, -8}}, {{0, 1, 0}},
                  {FOVY}, {{{AMBIENT}, {AMBIENT}, {AMBIENT}}}, {{l}})
    """)
    img = render(path).reshape(-1, 3).astype(np.float64)
    d = primary_rays()
    o = np.broadcast_to(EYE, d.shape)
    t, n, edge = hit_slab(o, d, top_only=True)
    oc = o - big_c
    b = np.einsum("ij,ij->i", oc, d)
    disc = b * b - (np.einsum("ij,ij->i", oc, oc) - big_r ** 2)
    ts = np.where(disc > 0, -b - np.sqrt(np.maximum(disc, 0)), np.inf)
    ground = np.isfinite(t) & (t < ts) & (edge > 0.02) & (np.abs(disc) > 0.05)
    assert ground.mean() > 0.3
    p = o + d * np.where(np.isfinite(t), t, 0)[:, None]
    l = light - p
    l /= np.linalg.norm(l, axis=1, keepdims=True)
    expected = KD * AMBIENT + np.maximum(l[:, 1], 0)[:, None] * KD * LIGHT_I
    err = np.abs(img - expected).max(axis=1)
    assert err[ground].max() < 2e-3, f"{(err[ground] > 2e-3).sum()} slab pixels wrongly shadowed at scale {k:g}"
