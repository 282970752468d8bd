"""Bump maps (height maps, finite differences in texture space) and tangent-space normal
maps: the perturbed normal against the closed-form normal of the displaced surface, and
the integrator's shading with it. Expected values are computed here with numpy."""
from __future__ import annotations

import numpy as np
import pytest
from shading_helpers import box_scene, core_texture, material, point_light, render_one, scale, translate

from raytracer import _core


def ramp(w=16, h=4):
    """Height h(u, v) = u exactly under bilinear lookup: texel x holds its centre's u."""
    col = (np.arange(w) + 0.5) / w
    return np.repeat(np.tile(col[None, :, None], (h, 1, 1)), 3, axis=2).astype(np.float32)


def unit(v):
    v = np.asarray(v, float)
    return v / np.linalg.norm(v)


@pytest.mark.parametrize("strength", [0.1, 0.5, 2.0, -1.0])
def test_height_ramp_tilts_the_normal_as_the_displaced_plane(strength):
    """p(u, v) = u dpdu + v dpdv + strength h(u, v) n with h = u: its normal is
    cross(dpdu + strength n, dpdv), on n's side."""
    n, dpdu, dpdv = np.array([0, 1.0, 0]), np.array([2.0, 0, 0]), np.array([0, 0, -3.0])
    got = _core.testing.bump_normal(core_texture(levels=[ramp()]), strength, n, dpdu, dpdv, 0.5, 0.5, 0.0)
    want = unit(np.cross(dpdu + strength * n, dpdv))
    want *= np.sign(want @ n)
    np.testing.assert_allclose(got, want, atol=1e-9)


def test_flat_height_or_zero_strength_keeps_the_normal():
    n, dpdu, dpdv = (0, 0, 1.0), (1.0, 0, 0), (0, 1.0, 0)
    flat = np.full((4, 4, 3), 0.7, np.float32)
    np.testing.assert_allclose(_core.testing.bump_normal(core_texture(levels=[flat]), 5.0, n, dpdu, dpdv, 0.3, 0.3), n,
                               atol=1e-12)
    np.testing.assert_allclose(_core.testing.bump_normal(core_texture(levels=[ramp()]), 0.0, n, dpdu, dpdv, 0.3, 0.3), n,
                               atol=1e-12)


def test_procedural_bump_matches_its_finite_difference():
    """A noise bump read in texture space (u, v, 0): the normal from the noise's own
    slope, estimated here by central differences of the texture itself."""
    tex = core_texture(kind="noise", scale=(8, 8, 8))
    n, dpdu, dpdv = np.array([0, 1.0, 0]), np.array([1.0, 0, 0]), np.array([0, 0, -1.0])
    u, v, s = 0.37, 0.61, 0.05

    def h(uu, vv):
        c, _ = _core.testing.texture_lookup(tex, np.array([[0, 0]], float), np.array([[uu, vv, 0]], float), np.zeros(1),
                                    np.ones(1))
        return c[0].mean()
    e = 1e-6
    dhdu, dhdv = (h(u + e, v) - h(u - e, v)) / (2 * e), (h(u, v + e) - h(u, v - e)) / (2 * e)
    want = unit(np.cross(dpdu + s * dhdu * n, dpdv + s * dhdv * n))
    want *= np.sign(want @ n)
    got = _core.testing.bump_normal(tex, s, n, dpdu, dpdv, u, v, 0.0)
    # The core steps 1/1000 of a pattern unit; the reference 1e-6: they agree to O(step^2).
    np.testing.assert_allclose(got, want, atol=1e-3)
    assert np.degrees(np.arccos(np.clip(got @ n, -1, 1))) > 0.5  # it does tilt


@pytest.mark.parametrize("colour", [(0.75, 0.5, 1.0), (0.5, 0.875, 0.75), (0.2, 0.3, 0.9)])
def test_normal_map_reads_tangent_space_normals(colour):
    """Texel c means the normal 2c - 1 in the frame (T along dp/du, B along dp/dv, N)."""
    img = np.tile(np.array(colour, np.float32), (4, 4, 1))
    n, dpdu, dpdv = np.array([0, 1.0, 0]), np.array([2.0, 0, 0]), np.array([0, 0, -3.0])
    m = 2 * np.array(colour) - 1
    want = unit(m[0] * unit(dpdu) + m[1] * unit(dpdv) + m[2] * n)
    got = _core.testing.bump_normal(core_texture(levels=[img], normal_map=True), 1.0, n, dpdu, dpdv, 0.5, 0.5)
    np.testing.assert_allclose(got, want, atol=1e-6)


def test_integrator_shades_with_the_bumped_normal():
    """A floor with a height ramp under a light far above: the diffuse term is kd (n'.l),
    n' the bumped normal built from the hit's own dp/du, dp/dv (Scene.surface_info)."""
    floor = translate(-5, -1, -5) @ scale(10, 1, 10)
    light = point_light((0, 1e4, 0))
    strength = 3.0  # the floor spans 10 units per unit of u: a ramp of 3 tilts it by 17 degrees
    row = material(kd=(1, 1, 1), bump=0, bump_strength=strength)
    scene = box_scene([floor], [row], textures=[core_texture(levels=[ramp()])], lights=[light])
    eye, view = np.array([0.3, 2.0, 0.2]), np.array([0.0, -1.0, 0.0])
    got = render_one(scene, eye=eye, view=view, up=(0, 0, -1), max_depth=0, background=(0, 0, 0))[0]
    info = scene.surface_info(eye[None], view[None])
    dpdu, dpdv, p = info["dpdu"][0], info["dpdv"][0], info["p"][0]
    n = np.array([0, 1.0, 0])
    nb = unit(np.cross(dpdu + strength * n, dpdv))   # h = u: dh/du = 1, dh/dv = 0
    nb *= np.sign(nb @ n)
    l = unit(np.array(light.position) - p)
    np.testing.assert_allclose(got, nb @ l, atol=1e-4)
    assert nb @ l < 0.999  # the bump visibly changes the shading


QUAD = """\
v -5 0 5
v 5 0 5
v 5 0 -5
v -5 0 -5
vt 0 0
vt 1 0
vt 1 1
vt 0 1
f 1/1 2/2 3/3 4/4
"""


@pytest.mark.parametrize("colour", [(0.75, 0.75, 1.0), (0.5, 0.25, 0.8)])
def test_normal_map_on_a_mesh_follows_its_vt_frame(colour):
    """A quad in the xz-plane whose vt runs u along +x and v along -z: a constant normal
    map texel c tilts the normal to 2c - 1 in the frame (+x, -z, +y); a far light up and
    towards -z (so that the sign of the v axis matters) gives kd (n'.l)."""
    mesh = _core.Mesh.parse(QUAD, "quad.obj")
    s = _core.Scene()
    s.add_mesh_instances(mesh, np.eye(4)[None, :3], np.array([0], np.int32))
    s.set_materials([material(kd=(1, 1, 1), bump=0)])
    img = np.tile(np.array(colour, np.float32), (4, 4, 1))
    s.set_textures([core_texture(levels=[img], normal_map=True)])
    s.set_lights([point_light((0, 1e6, -1e6))])
    s.commit()
    got = render_one(s, eye=(0.5, 3, 0.5), view=(0, -1, 0), up=(0, 0, -1), max_depth=0, background=(0, 0, 0))[0]
    m = 2 * np.array(colour) - 1
    n = unit(m[0] * np.array([1, 0, 0]) + m[1] * np.array([0, 0, -1]) + m[2] * np.array([0, 1, 0]))
    l = unit([0, 1, -1])
    np.testing.assert_allclose(got, max(n @ l, 0), atol=1e-5)
    flipped = unit(m[0] * np.array([1, 0, 0]) - m[1] * np.array([0, 0, -1]) + m[2] * np.array([0, 1, 0]))
    assert abs(flipped @ l - n @ l) > 0.05  # the test tells the v axis's sign
