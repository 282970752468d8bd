"""Dielectric materials: exact Fresnel reflectance, Snell's law, total internal reflection
and Beer-Lambert absorption, in the core's building blocks and through the Whitted
integrator. Expected values are closed forms computed here with numpy."""
from __future__ import annotations

import numpy as np
import pytest
from shading_helpers import box_scene, material, point_light, render_one, rotate_y, scale, translate

from raytracer import _core


def fresnel_numpy(theta_i, n1, n2):
    """Reflectance and transmittance from the amplitude coefficients (Hecht, Optics 4.4)."""
    ci = np.cos(theta_i)
    st = n1 / n2 * np.sin(theta_i)
    ct = np.sqrt(1 - st ** 2)
    rs = (n1 * ci - n2 * ct) / (n1 * ci + n2 * ct)
    rp = (n2 * ci - n1 * ct) / (n2 * ci + n1 * ct)
    ts = 2 * n1 * ci / (n1 * ci + n2 * ct)
    tp = 2 * n1 * ci / (n2 * ci + n1 * ct)
    # Power transmittance carries the ratio of beam cross-sections and speeds.
    k = (n2 * ct) / (n1 * ci)
    return 0.5 * (rs ** 2 + rp ** 2), 0.5 * k * (ts ** 2 + tp ** 2)


@pytest.mark.parametrize("n1,n2", [(1.0, 1.5), (1.0, 1.33), (1.0, 2.4), (1.5, 1.0), (1.33, 1.0), (1.2, 1.7)])
def test_fresnel_reflectance_plus_transmittance_is_one(n1, n2):
    crit = np.arcsin(min(1.0, n2 / n1))
    theta = np.linspace(0, crit - 1e-3, 200)
    R = _core.testing.fresnel_dielectric(np.cos(theta), n1, n2)
    R_ref, T_ref = fresnel_numpy(theta, n1, n2)
    np.testing.assert_allclose(R, R_ref, atol=1e-12)
    np.testing.assert_allclose(R + T_ref, 1.0, atol=1e-12)


def test_fresnel_known_values():
    # Normal incidence ((n1-n2)/(n1+n2))^2; Brewster's angle: p vanishes, R = rs^2 / 2.
    assert _core.testing.fresnel_dielectric(1.0, 1.0, 1.5) == pytest.approx(0.04, abs=1e-15)
    brewster = np.arctan(1.5)
    tt = np.arcsin(np.sin(brewster) / 1.5)
    rs = -np.sin(brewster - tt) / np.sin(brewster + tt)
    assert _core.testing.fresnel_dielectric(np.cos(brewster), 1.0, 1.5) == pytest.approx(0.5 * rs ** 2, abs=1e-12)
    assert _core.testing.fresnel_dielectric(0.0, 1.0, 1.5) == pytest.approx(1.0)


def test_total_internal_reflection_beyond_the_critical_angle():
    crit = np.arcsin(1 / 1.5)
    for theta in [crit + 1e-4, crit + 0.1, 1.2, np.pi / 2 - 1e-6]:
        assert _core.testing.fresnel_dielectric(np.cos(theta), 1.5, 1.0) == 1.0
        d = (np.sin(theta), -np.cos(theta), 0.0)
        assert _core.testing.refract(d, (0, 1, 0), 1.5) is None
    theta = crit - 1e-3
    assert _core.testing.fresnel_dielectric(np.cos(theta), 1.5, 1.0) < 1.0
    assert _core.testing.refract((np.sin(theta), -np.cos(theta), 0), (0, 1, 0), 1.5) is not None


@pytest.mark.parametrize("theta_deg", [0.0, 20.0, 45.0, 70.0])
def test_snell_law_directions(theta_deg):
    th = np.radians(theta_deg)
    for eta in (1 / 1.5, 1 / 1.33, 1 / 2.4, 1.33 / 1.5):
        d = np.array([np.sin(th), -np.cos(th), 0.0])
        t = np.array(_core.testing.refract(d, (0, 1, 0), eta))
        assert np.linalg.norm(t) == pytest.approx(1.0)
        # n1 sin(theta_i) = n2 sin(theta_t), in the plane of incidence, going on through.
        assert t[0] == pytest.approx(eta * np.sin(th), abs=1e-12)
        assert t[1] < 0 and abs(t[2]) < 1e-15


@pytest.mark.parametrize("theta_deg", [10.0, 35.0, 60.0])
def test_ray_through_a_glass_slab_comes_out_parallel_and_displaced(theta_deg):
    """Follow one ray through a slab of thickness d with the core's hits and refraction:
    it leaves parallel to how it came, shifted sideways by d sin(i - t) / cos(t)."""
    d_slab, n = 0.4, 1.5
    slab = rotate_y(theta_deg) @ translate(-10, -10, -d_slab / 2) @ scale(20, 20, d_slab)
    scene = box_scene([slab], [material(transmit=(1, 1, 1), ior=n)])
    o0, d0 = np.array([0.0, 0.3, 5.0]), np.array([0.0, 0.0, -1.0])
    t1, n1, _ = scene.intersect(o0[None], d0[None])
    p1 = o0 + t1[0] * d0
    d1 = np.array(_core.testing.refract(d0, n1[0], 1 / n))
    t2, n2, _ = scene.intersect((p1 + 1e-7 * d1)[None], d1[None])
    p2 = p1 + 1e-7 * d1 + t2[0] * d1
    d2 = np.array(_core.testing.refract(d1, n2[0], n))
    np.testing.assert_allclose(d2, d0, atol=1e-12)
    i, t = np.radians(theta_deg), np.arcsin(np.sin(np.radians(theta_deg)) / n)
    shift = np.linalg.norm(np.cross(p2 - o0, d0))   # distance of the exit line from the entry line
    assert shift == pytest.approx(d_slab * np.sin(i - t) / np.cos(t), abs=1e-6)


def slab_seen_through(theta_deg, n, sigma, d_slab=0.5):
    """Whitted radiance of one ray through a tilted slab in a uniform white background."""
    slab = rotate_y(theta_deg) @ translate(-10, -10, -d_slab / 2) @ scale(20, 20, d_slab)
    scene = box_scene([slab], [material(transmit=(1, 1, 1), ior=n, absorption=sigma)])
    return render_one(scene, eye=(0, 0.1, 5), view=(0, 0, -1))[0]


@pytest.mark.parametrize("theta_deg,n", [(0.0, 1.5), (30.0, 1.5), (55.0, 1.33), (70.0, 2.0)])
def test_clear_slab_in_uniform_light_is_invisible(theta_deg, n):
    """Fresnel splitting conserves energy: whatever is reflected or transmitted at each
    interface, a clear slab in a uniform background sends back the background."""
    L = slab_seen_through(theta_deg, n, (0, 0, 0))
    np.testing.assert_allclose(L, 1.0, atol=2e-3)


@pytest.mark.parametrize("theta_deg", [0.0, 40.0])
def test_absorbing_slab_matches_the_multiple_reflection_series(theta_deg):
    """R + (1-R)^2 a (1 + R a) / (1 - R^2 a^2), a = exp(-sigma d / cos t): the light
    transmitted after 2k internal reflections plus that reflected back out."""
    n, d_slab, sigma = 1.5, 0.5, np.array([0.2, 1.0, 3.0])
    L = slab_seen_through(theta_deg, n, tuple(sigma), d_slab)
    i = np.radians(theta_deg)
    t = np.arcsin(np.sin(i) / n)
    R = fresnel_numpy(i, 1.0, n)[0]
    a = np.exp(-sigma * d_slab / np.cos(t))
    expected = R + (1 - R) ** 2 * a * (1 + R * a) / (1 - R ** 2 * a ** 2)
    np.testing.assert_allclose(L, expected, atol=2e-3)


def test_beer_lambert_without_interfaces():
    """ior 1: no refraction and no reflection, so only exp(-sigma d) remains."""
    sigma, d_slab = np.array([0.5, 1.0, 2.0]), 0.7
    L = slab_seen_through(0.0, 1.0, tuple(sigma), d_slab)
    # rtol: rays restart 1e-5 (relative) off each surface and Embree reports t in float.
    np.testing.assert_allclose(L, np.exp(-sigma * d_slab), rtol=2e-4)


def test_nested_solids_use_the_surrounding_medium():
    """A water-filled (n 1.33) hole in glass (n 1.5): at the glass/water interface the ray
    meets eta 1.5 -> 1.33, not 1 -> 1.33. With uniform light everything still adds to 1,
    and a ray ending inside both solids is absorbed by the innermost one only."""
    glass = rotate_y(0) @ translate(-10, -10, -1) @ scale(20, 20, 2)
    water = translate(-5, -5, -0.5) @ scale(10, 10, 1)
    rows = [material(transmit=(1, 1, 1), ior=1.5), material(transmit=(1, 1, 1), ior=1.33)]
    L = render_one(box_scene([glass, water], rows), eye=(0, 0.1, 5), view=(0.3, 0, -1))[0]
    np.testing.assert_allclose(L, 1.0, atol=2e-3)
    # The same pair absorbing in the water only: attenuation over the water's path alone.
    rows = [material(transmit=(1, 1, 1), ior=1.0),
            material(transmit=(1, 1, 1), ior=1.0, absorption=(1.0, 1.0, 1.0))]
    L = render_one(box_scene([glass, water], rows), eye=(0, 0.1, 5), view=(0, 0, -1))[0]
    np.testing.assert_allclose(L, np.exp(-1.0), rtol=2e-4)


def test_total_internal_reflection_traps_light_in_a_glass_cube():
    """From inside a glass cube, a ray whose direction cosines with every face are all
    below cos(critical) = 0.745 reflects totally at every wall: no background gets in.
    A ray at near-normal incidence escapes with (1 - R) of the background."""
    cube = translate(-1, -1, -1) @ scale(2, 2, 2)
    scene = box_scene([cube], [material(transmit=(1, 1, 1), ior=1.5)])
    trapped = render_one(scene, eye=(0.1, 0.05, 0.02), view=(1, 0.9, 0.8), up=(0, 0, 1), max_depth=8)[0]
    assert np.all(trapped == 0)
    scene = box_scene([cube], [material(transmit=(1, 1, 1), ior=1.5)])
    out = render_one(scene, eye=(0, 0, 0), view=(0, 0, -1), max_depth=1)[0]
    np.testing.assert_allclose(out, 1 - 0.04, atol=1e-9)


def test_transparent_shadow_is_tinted_by_transmit():
    """A point light above a transparent sheet with transmit {0.5, 0.25, 1}: the floor
    under it gets the light times that colour once per surface crossed, twice for the
    sheet's two faces (shadow rays pass transparent surfaces, unbent)."""
    floor = translate(-5, -1, -5) @ scale(10, 1, 10)          # top face at y = 0
    sheet = translate(-5, 1, -5) @ scale(10, 0.1, 10)
    light = point_light((0, 3, 0))
    rows = [material(kd=(1, 1, 1)), material(transmit=(0.5, 0.25, 1.0), ior=1.0)]
    lit = render_one(box_scene([floor, sheet], rows, lights=[light]), eye=(0, 0.5, 0.01), view=(0, -1, 0),
                     up=(0, 0, -1), max_depth=0, background=(0, 0, 0))[0]
    # Directly below the light: n.l = 1, distance 3 (falloff 1: no attenuation).
    np.testing.assert_allclose(lit, np.array([0.5, 0.25, 1.0]) ** 2, atol=1e-5)
    rows[1] = material(kd=(0.5, 0.5, 0.5))
    dark = render_one(box_scene([floor, sheet], rows, lights=[light]), eye=(0, 0.5, 0.01), view=(0, -1, 0),
                      up=(0, 0, -1), max_depth=0, background=(0, 0, 0))[0]
    assert np.all(dark == 0)


def test_an_amplifying_material_cannot_explode_the_ray_count():
    """reflect 1 plus transmit 1 doubles the energy at every hit, so the throughput cut-off
    never stops it; the per-chunk ray cap does (64 rays a sample a bounce at most)."""
    cube = translate(-1, -1, -1) @ scale(2, 2, 2)
    scene = box_scene([cube], [material(reflect=(1, 1, 1), transmit=(1, 1, 1), ior=1.5)])
    cam = {"eye": [0.1, 0.2, 0.05], "view": [1, 0.9, 0.8], "up": [0, 0, 1], "fovy": 30.0, "width": 16, "height": 16}
    opts = _core.IntegratorOptions(ambient=[0, 0, 0], background_top=[1, 1, 1], background_bottom=[1, 1, 1],
                                   max_depth=60, threads=1)
    xy = np.array([[x + 0.5, y + 0.5] for y in range(16) for x in range(16)], np.float32)
    radiance, counts = _core.testing.render_whitted(scene, cam, xy, opts)
    assert np.all(np.isfinite(radiance))
    assert counts["secondary"] <= 60 * 64 * 256


def test_a_csg_solid_is_one_medium_whichever_leaf_the_ray_leaves_through(tmp_path):
    # Two glass boxes joined by a union: the ray enters through the front box's face and
    # leaves through the back box's. Inside, the medium is the material it entered through
    # (absorption 0.5 per unit over 2 units); once out, nothing more is absorbed. Tracking
    # media by material instead would never see the ray leave, and the background behind
    # would go black.
    scene = tmp_path / "lens.lua"
    scene.write_text("""
        local front = gr.cube('front')
        front:set_material(gr.material{kd={0,0,0}, transmit=1, ior=1, absorption=0.5})
        local back = gr.cube('back')
        back:translate(0, 0, -1)
        back:set_material(gr.material{kd={0,0,0}, transmit=1, ior=1})
        local solid = gr.union(front, back)
        solid:translate(-0.5, -0.5, 0)
        gr.render(solid, 'x.png', 1, 1, {0, 0, 5}, {0, 0, -1}, {0, 1, 0}, 10, {0, 0, 0}, {},
                  {background = {1, 1, 1}})
    """)
    from raytracer.api import render
    pixel = render(scene)[0, 0]
    np.testing.assert_allclose(pixel, np.exp(-0.5 * 2.0), rtol=1e-4)
