"""Emissive materials as area lights (ext/lights/area_light.h) against closed forms.

Under the Whitted integrator a lit point with Phong terms f(l) = kd max(0, n.l) + ks ...
receives the integral of L_e f(l) over the solid angle of the emitter's front side. For a
diffuse point (ks = 0, kd = 1) that is L_e times the cosine-weighted solid angle, whose
closed forms are the classic form factors: a disc of radius R at height h on the axis of
a point facing it gives pi R^2 / (R^2 + h^2); a sphere of radius r at distance d from a
point facing its centre gives pi r^2 / d^2. Expected values come from these formulas,
never from the renderer."""
from __future__ import annotations

import math

import numpy as np
import pytest

from raytracer import _core

SPHERE, BOX, DISC, RECTANGLE, MESH = _core.ShapeKind.sphere, _core.ShapeKind.box, _core.ShapeKind.disc, _core.ShapeKind.rectangle, _core.ShapeKind.mesh


def row(kd=(0, 0, 0), **fields):
    """A core material (_core.Material), black unless kd is given."""
    return _core.Material(kd=kd, **fields)


def translate(x, y, z):
    m = np.eye(4)
    m[:3, 3] = (x, y, z)
    return m


def rotate_x(degrees):
    a = math.radians(degrees)
    m = np.eye(4)
    m[1, 1], m[1, 2], m[2, 1], m[2, 2] = math.cos(a), -math.sin(a), math.sin(a), math.cos(a)
    return m


def scale(x, y, z):
    return np.diag([x, y, z, 1.0])


def scene_of(kinds, matrices, materials, rows, lights=()):
    s = _core.Scene()
    s.add_shapes(np.array(kinds, np.int32), np.array([np.asarray(m, float)[:3] for m in matrices]),
                 np.array(materials, np.int32))
    s.set_materials(rows)
    s.set_textures([])
    s.set_lights(list(lights))
    s.commit()
    return s


def radiance(scene, eye, view, samples=64, up=(0, 0, -1), background=(0, 0, 0), threads=1, max_depth=5,
             sampler=_core.SamplerKind.sobol, film=None):
    """Mean radiance of `samples` samples (pixel 0, sample indices 0..samples-1) of the ray
    through the centre of a 1x1 image. The area lights are the scene's emissive primitives,
    which the core finds itself."""
    cam = {"eye": list(eye), "view": list(view), "up": list(up), "fovy": 30.0, "width": 1, "height": 1}
    opts = _core.IntegratorOptions(ambient=[0, 0, 0], background_top=list(background), background_bottom=list(background),
                                   max_depth=max_depth, threads=threads, seed=0, sampler=sampler)
    xy = np.tile(np.array([[0.5, 0.5]], np.float32), (samples, 1)) if film is None else film
    ids = np.stack([np.zeros(len(xy), np.uint32), np.arange(len(xy), dtype=np.uint32)], axis=1)
    rad, counts = _core.testing.render_whitted(scene, cam, xy, opts, None, ids)
    return rad.astype(np.float64), counts


def floor_and_disc(R, h, light_samples=64, Le=2.0):
    """A diffuse white floor (rectangle, 100 x 100 at y = 0) under an emissive disc of
    radius R at height h facing down."""
    kinds = [RECTANGLE, DISC]
    mats = [translate(0, 0, 0) @ scale(50, 1, 50), translate(0, h, 0) @ rotate_x(180) @ scale(R, 1, R)]
    rows = [row(kd=(1, 1, 1)), row(emission=(Le, Le, Le), light_samples=light_samples)]
    return scene_of(kinds, mats, [0, 1], rows)


@pytest.mark.parametrize("R,h", [(1.0, 1.0), (3.0, 0.7), (0.5, 2.0)])
def test_point_under_a_disc_gets_the_form_factor(R, h):
    Le = 2.0
    scene = floor_and_disc(R, h, Le=Le)
    rad, _ = radiance(scene, (0, h / 2, 0), (0, -1, 0))   # the camera between disc and floor
    expected = Le * math.pi * R * R / (R * R + h * h)
    assert rad.mean(axis=0) == pytest.approx([expected] * 3, rel=5e-3)


def test_small_far_disc_is_a_point_light_of_intensity_le_times_area():
    """A disc of radius 0.02 at 10 units, facing a tilted glossy receiver, against the
    classic point light of intensity L_e * pi r^2 with falloff {0, 0, 1}: the closed form
    kd cos(i) I / d^2 + ks (r.v)^p I / d^2 of the receiver."""
    Le, r, d = 50.0, 0.02, 10.0
    kd, ks, p = np.array([0.7, 0.5, 0.3]), np.array([0.3, 0.3, 0.3]), 8
    # Receiver: a rectangle at the origin tilted 30 degrees about x; the light straight
    # above (facing down, so it faces the receiver's point at cos 1 on its own side).
    tilt = rotate_x(30)
    kinds = [RECTANGLE, DISC]
    mats = [tilt @ scale(5, 1, 5), translate(0, d, 0) @ rotate_x(180) @ scale(r, 1, r)]
    rows = [row(kd=kd, ks=ks, shininess=p), row(emission=(Le, Le, Le), light_samples=4)]
    scene = scene_of(kinds, mats, [0, 1], rows)
    eye = np.array([0.0, 3.0, 3.0])
    rad, _ = radiance(scene, eye, -eye, samples=4, up=(0, 1, 0))
    n = tilt[:3, :3] @ np.array([0, 1, 0])
    l = np.array([0, 1, 0])
    v = eye / np.linalg.norm(eye)
    refl = 2 * n.dot(l) * n - l
    intensity = Le * math.pi * r * r / (d * d)   # falloff {0, 0, 1}; cos at the light = 1
    expected = (kd * n.dot(l) + ks * max(0.0, refl.dot(v)) ** p) * intensity
    assert rad.mean(axis=0) == pytest.approx(expected, rel=2e-3)
    # The same through the core's point light, for comparison.
    point = scene_of(kinds[:1], mats[:1], [0], rows[:1], lights=[_core.PointLight(
        position=(0, d, 0), colour=(intensity * d * d,) * 3, falloff=(0, 0, 1))])
    prad, _ = radiance(point, eye, -eye, samples=1, up=(0, 1, 0))
    assert rad.mean(axis=0) == pytest.approx(prad[0], rel=2e-3)


@pytest.mark.parametrize("stretch", [1.0, 1.0 + 1e-6])
def test_sphere_light_gives_pi_r2_over_d2(stretch):
    """A round sphere is sampled by its cone, an ellipsoid (here one a millionth off round)
    by area: both must give the closed form pi r^2 / d^2 for a point facing the centre."""
    Le, r, d = 3.0, 0.6, 2.5
    kinds = [RECTANGLE, SPHERE]
    mats = [scale(50, 1, 50), translate(0, d, 0) @ scale(r, r * stretch, r)]
    rows = [row(kd=(1, 1, 1)), row(emission=(Le, Le, Le), light_samples=256)]
    scene = scene_of(kinds, mats, [0, 1], rows)
    rad, _ = radiance(scene, (0, 0.5, 0), (0, -1, 0))
    assert rad.mean(axis=0) == pytest.approx([Le * math.pi * r * r / (d * d)] * 3, rel=1e-2 if stretch != 1 else 5e-3)


@pytest.mark.parametrize("mirror", [1, -1])
def test_rectangle_light_matches_the_form_factor(mirror):
    """A 1 x 2 rectangle (half-sides a, b) at height h centred over the point: four
    quarters, each an a x b rectangle above a corner, whose form factor (Howell's catalogue,
    differential area to a parallel rectangle) times pi is
    (a/sqrt(a^2+h^2) atan(b/sqrt(a^2+h^2)) + b/sqrt(b^2+h^2) atan(a/sqrt(b^2+h^2))) / 2."""
    Le, a, b, h = 1.5, 0.5, 1.0, 0.8
    kinds = [RECTANGLE, RECTANGLE]
    mats = [scale(50, 1, 50), translate(0, h, 0) @ rotate_x(180) @ scale(mirror * a, 1, b)]   # -1: mirrored
    rows = [row(kd=(1, 1, 1)), row(emission=(Le, Le, Le), light_samples=256)]
    scene = scene_of(kinds, mats, [0, 1], rows)
    rad, _ = radiance(scene, (0, h / 2, 0), (0, -1, 0))
    ah, bh = math.hypot(a, h), math.hypot(b, h)
    # Corner form factor of an a x b rectangle at height h above a corner, times pi.
    quarter = 0.5 * (a / ah * math.atan(b / ah) + b / bh * math.atan(a / bh))
    expected = Le * 4 * quarter
    assert rad.mean(axis=0) == pytest.approx([expected] * 3, rel=5e-3)
    # The side that lights is the side the camera sees emitting, mirrored or not.
    seen, _ = radiance(scene, (0, h / 2, 0), (0, 1, 0), samples=1)
    np.testing.assert_allclose(seen[0], [Le] * 3, rtol=1e-6)


def test_emitters_are_one_sided_and_seen_directly_and_in_mirrors():
    Le = 4.0
    # A disc at y = 1 facing +y; a camera above sees its front, one below its back.
    kinds = [DISC]
    mats = [translate(0, 1, 0) @ scale(2, 1, 2)]
    scene = scene_of(kinds, mats, [0], [row(emission=(Le, 2 * Le, 3 * Le))])
    above, _ = radiance(scene, (0, 5, 0), (0, -1, 0), samples=1)
    below, _ = radiance(scene, (0, -5, 0), (0, 1, 0), samples=1)
    np.testing.assert_allclose(above[0], [Le, 2 * Le, 3 * Le], rtol=1e-6)
    np.testing.assert_array_equal(below[0], [0, 0, 0])
    # Seen in a mirror of reflectivity 0.5 (the floor) from beside the disc.
    kinds = [RECTANGLE, DISC]
    mats = [scale(50, 1, 50), translate(0, 2, -2) @ rotate_x(180) @ scale(1, 1, 1)]
    rows = [row(reflect=(0.5, 0.5, 0.5)), row(emission=(Le, Le, Le))]
    scene = scene_of(kinds, mats, [0, 1], rows)
    # From (0, 2, 2) looking at the floor point (0, 0, 0) the mirror ray goes to (0, 2, -2).
    mirrored, _ = radiance(scene, (0, 2, 2), (0, -2, -2), samples=1,
                           up=(0, 1, 0))
    np.testing.assert_allclose(mirrored[0], [0.5 * Le] * 3, rtol=1e-6)


def test_occluder_casts_a_shadow_from_an_area_light():
    """A wide blocker between the disc and the point takes all of its light: the shadow
    rays stop short of the emitter but not of what is in between."""
    free, _ = radiance(floor_and_disc(1.0, 2.0), (0, 0.5, 0), (0, -1, 0))
    kinds = [RECTANGLE, DISC, RECTANGLE]
    mats = [scale(50, 1, 50), translate(0, 2, 0) @ rotate_x(180), translate(0, 1.5, 0) @ scale(3, 1, 3)]
    rows = [row(kd=(1, 1, 1)), row(emission=(2, 2, 2), light_samples=64), row(kd=(1, 1, 1))]
    blocked_scene = scene_of(kinds, mats, [0, 1, 2], rows)
    blocked, _ = radiance(blocked_scene, (0, 0.5, 0), (0, -1, 0))
    assert free.mean() > 0.5
    np.testing.assert_array_equal(blocked, 0)


def test_area_light_samples_are_the_same_at_any_thread_count():
    scene = floor_and_disc(1.0, 1.0, light_samples=8)
    film = np.random.default_rng(3).uniform(0, 1, (5000, 2)).astype(np.float32)
    a, _ = radiance(scene, (0, 0.5, 0), (0, -1, 0), film=film, threads=1)
    b, _ = radiance(scene, (0, 0.5, 0), (0, -1, 0), film=film, threads=2)
    np.testing.assert_array_equal(a, b)


def test_sample_area_light_weights_integrate_to_the_solid_angle():
    """Each sample's weight is the solid angle it stands for: over many samples they
    average to the emitter's solid angle (for a disc of radius R at height h on axis,
    2 pi (1 - h / sqrt(h^2 + R^2)))."""
    R, h = 1.3, 0.9
    m = (translate(0, h, 0) @ rotate_x(180) @ scale(R, 1, R))[:3]
    u = np.random.default_rng(1).uniform(0, 1, (200000, 2))
    s = _core.testing.sample_area_light(DISC, m, [0, 0, 0], u)
    assert s[:, 4].mean() == pytest.approx(2 * math.pi * (1 - h / math.hypot(h, R)), rel=5e-3)
    # Every direction points at the disc and its distance reaches the plane y = h.
    np.testing.assert_allclose(s[:, 1] * s[:, 3], h, rtol=1e-9)


# A 2 x 1 quad at y = 0 (x in [-1, 1], z in [-0.5, 0.5]) in two triangles, counter-clockwise
# seen from above (+y), as OBJ files wind outward faces.
QUAD_UP = """v -1 0 -0.5
v -1 0 0.5
v 1 0 0.5
v 1 0 -0.5
f 1 2 3
f 1 3 4
"""


def mesh_light_scene(h, Le, matrix=None, floor=True):
    """The emissive quad mesh turned over (facing down) at height h over a white floor."""
    mesh = _core.Mesh.parse(QUAD_UP, "quad.obj")
    m = (translate(0, h, 0) @ rotate_x(180)) if matrix is None else matrix
    s = _core.Scene()
    s.add_shapes(np.array([RECTANGLE], np.int32), scale(50, 1, 50)[None, :3], np.array([0], np.int32))
    s.add_mesh_instances(mesh, m[None, :3], np.array([1], np.int32))
    s.set_materials([row(kd=(1, 1, 1)), row(emission=(Le, Le, Le), light_samples=256)])
    s.set_textures([])
    s.set_lights([])
    s.commit()
    return s


def radiance_meshes(scene, eye, view, samples=64, up=(0, 0, -1)):
    cam = {"eye": list(eye), "view": list(view), "up": list(up), "fovy": 30.0, "width": 1, "height": 1}
    opts = _core.IntegratorOptions(ambient=[0, 0, 0], background_top=[0, 0, 0], background_bottom=[0, 0, 0], max_depth=5,
                                   threads=1, seed=0, sampler=_core.SamplerKind.sobol)
    xy = np.tile(np.array([[0.5, 0.5]], np.float32), (samples, 1))
    ids = np.stack([np.zeros(samples, np.uint32), np.arange(samples, dtype=np.uint32)], axis=1)
    return _core.testing.render_whitted(scene, cam, xy, opts, None, ids)[0].astype(np.float64)


@pytest.mark.parametrize("mirrored", [False, True])
def test_emissive_mesh_is_seen_from_its_front_and_lights_by_its_form_factor(mirrored):
    """The quad mesh, turned to face down, against the closed form of a 2 x 1 rectangle
    (half-sides 1, 0.5) centred above the point; seen from below it shows its emission,
    from above nothing. Mirrored (scale x by -1, which keeps the quad but flips the
    triangles' winding in the world) it must behave the same."""
    Le, h, a, b = 2.0, 0.8, 1.0, 0.5
    flip = scale(-1, 1, 1) if mirrored else np.eye(4)
    scene = mesh_light_scene(h, Le, translate(0, h, 0) @ rotate_x(180) @ flip)
    assert list(scene.area_lights.kinds) == [MESH] and list(scene.area_lights.solids) == [1]
    lit = radiance_meshes(scene, (0, h / 2, 0), (0, -1, 0))
    ah, bh = math.hypot(a, h), math.hypot(b, h)
    expected = Le * 4 * 0.5 * (a / ah * math.atan(b / ah) + b / bh * math.atan(a / bh))
    assert lit.mean(axis=0) == pytest.approx([expected] * 3, rel=5e-3)
    seen = radiance_meshes(scene, (0, h / 2, 0), (0, 1, 0), samples=1)
    np.testing.assert_allclose(seen[0], [Le] * 3, rtol=1e-6)


def test_mesh_light_samples_spread_by_area():
    """Two triangles of very different size: the samples' weights still average to the
    quad's solid angle (area-proportional selection is what makes that hold)."""
    # A B C is half of the 2 x 1 quad; A C E and E C D split the other half 0.95 : 0.05.
    text = "v -1 0 -0.5\nv -1 0 0.5\nv 1 0 0.5\nv 1 0 -0.5\nv 0.9 0 -0.5\nf 1 2 3\nf 1 3 5\nf 5 3 4\n"
    mesh = _core.Mesh.parse(text, "uneven.obj")
    m = translate(0, 1, 0) @ rotate_x(180)
    s = _core.Scene()
    s.add_shapes(np.array([RECTANGLE], np.int32), scale(50, 1, 50)[None, :3], np.array([0], np.int32))
    s.add_mesh_instances(mesh, m[None, :3], np.array([1], np.int32))
    s.set_materials([row(kd=(1, 1, 1)), row(emission=(1, 1, 1), light_samples=256)])
    s.set_textures([])
    s.set_lights([])
    s.commit()
    lit = radiance_meshes(s, (0, 0.5, 0), (0, -1, 0))
    ah, bh = math.hypot(1, 1), math.hypot(0.5, 1)
    expected = 4 * 0.5 * (1 / ah * math.atan(0.5 / ah) + 0.5 / bh * math.atan(1 / bh))
    assert lit.mean(axis=0) == pytest.approx([expected] * 3, rel=5e-3)


def test_emissive_box_is_six_outward_rectangles():
    """The core turns an emissive box into six rectangle lights (lights/scene_lights.cpp):
    from a point just outside each face, that face (and only faces turned towards the
    point) has weight; the faces' areas add up to the box's surface; and the bottom face
    of a box over a floor lights it by the rectangle's form factor."""
    box = translate(-1, 0.8, -0.5) @ scale(2, 0.5, 1)          # x in [-1, 1], y in [0.8, 1.3], z in [-0.5, 0.5]
    kinds, mats = [RECTANGLE, BOX], [scale(50, 1, 50), box]
    scene = scene_of(kinds, mats, [0, 1], [row(kd=(1, 1, 1)), row(emission=(2, 2, 2), light_samples=256)])
    lights = scene.area_lights
    assert len(lights) == 6 and (lights.kinds == RECTANGLE).all() and (lights.materials == 1).all()
    assert (lights.solids == 1).all()                            # each face's primitive: the box
    u = np.random.default_rng(0).uniform(0, 1, (4000, 2))
    centre = np.array([0, 1.05, 0])
    outside = [centre + np.array(d) for d in ([0, 0.3, 0], [0, -0.3, 0], [1.2, 0, 0], [-1.2, 0, 0], [0, 0, 0.7],
                                              [0, 0, -0.7])]
    faces = lights.matrices
    seen = np.array([[(_core.testing.sample_area_light(RECTANGLE, f, p, u)[:, 4] > 0).mean() for f in faces]
                     for p in outside])
    np.testing.assert_array_equal(seen > 0.99, np.eye(6, dtype=bool))  # each point sees exactly its face
    inside = [(_core.testing.sample_area_light(RECTANGLE, f, centre, u)[:, 4] > 0).any() for f in faces]
    assert not any(inside)
    # Areas: |det| of each face's linear part times the rectangle's 4, summed: 2 (2*0.5 + 2*1 + 0.5*1).
    areas = [4 * np.linalg.norm(np.cross(f[:, 0], f[:, 2])) for f in faces]
    assert sum(areas) == pytest.approx(2 * (2 * 0.5 + 2 * 1 + 0.5 * 1))
    # The bottom face (2 x 1 at height 0.8) over a white floor point.
    lit, _ = radiance(scene, (0, 0.4, 0), (0, -1, 0))
    h, a, b = 0.8, 1.0, 0.5
    ah, bh = math.hypot(a, h), math.hypot(b, h)
    expected = 2.0 * 4 * 0.5 * (a / ah * math.atan(b / ah) + b / bh * math.atan(a / bh))
    assert lit.mean(axis=0) == pytest.approx([expected] * 3, rel=5e-3)
